"""The closed-loop block diagram as a picture: Drake's Graphviz output,
rendered to SVG when Graphviz's ``dot`` is installed (the ``.dot`` text is
always written)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

DIAGRAM_DEPTH = 2
"""Subsystems shown: the closed loop and the inside of the world diagram."""


def write_diagram_picture(scenario, out_stem) -> list[Path]:
    """Writes ``<out_stem>.dot`` and, if Graphviz's ``dot`` is available,
    ``<out_stem>.svg``; without it an older ``.svg`` there is removed (it would
    show another diagram) and a note says so. The ``.dot`` text is the same
    for the same scenario and code: systems are built in a fixed order."""
    from fpm_drake.simulation import make_closed_loop

    loop = make_closed_loop(scenario, log_pmfs=False)
    dot_text = loop.diagram.GetGraphvizString(max_depth=DIAGRAM_DEPTH)
    stem = Path(out_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    dot_path = stem.with_suffix(".dot")
    dot_path.write_text(dot_text)
    written = [dot_path]
    dot = shutil.which("dot")
    svg_path = stem.with_suffix(".svg")
    if dot is not None:
        subprocess.run([dot, "-Tsvg", str(dot_path), "-o", str(svg_path)], check=True)
        written.append(svg_path)
    else:
        if svg_path.exists():
            svg_path.unlink()
        print(f"note: Graphviz's dot is not installed: no {svg_path.name} written "
              f"(apt-get install graphviz); {dot_path.name} can be rendered elsewhere",
              file=sys.stderr)
    return written
