"""The closed-loop block diagram as a picture: Drake's Graphviz output,
rendered to SVG when Graphviz's ``dot`` is installed (the ``.dot`` text is
always written)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

DIAGRAM_DEPTH = 2
"""Subsystems shown: the closed loop and the inside of the world diagram."""


def write_diagram_picture(scenario, out_stem) -> list[Path]:
    """Writes ``<out_stem>.dot`` and, if ``dot`` is available, ``<out_stem>.svg``."""
    from fpm_drake.simulation import make_closed_loop

    loop = make_closed_loop(scenario, log_pmfs=False)
    dot_text = loop.diagram.GetGraphvizString(max_depth=DIAGRAM_DEPTH)
    stem = Path(out_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    dot_path = stem.with_suffix(".dot")
    dot_path.write_text(dot_text)
    written = [dot_path]
    dot = shutil.which("dot")
    if dot is not None:
        svg_path = stem.with_suffix(".svg")
        subprocess.run([dot, "-Tsvg", str(dot_path), "-o", str(svg_path)], check=True)
        written.append(svg_path)
    return written
