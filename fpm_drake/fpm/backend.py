"""Which implementation runs the per-step kernels: the numpy reference or the
compiled core.

The numpy functions of this package are the reference: readable, faithful to
the paper and what docs/design.md explains. Those marked with :func:`kernel`
have a twin in C++ (``src/fpm_core/``, built by ``pip install -e .`` as
``fpm_drake.fpm._core``; the adapters in :mod:`fpm_drake.fpm._compiled`) that
returns the same values bit for bit (``tests/test_compiled.py``). The
environment variable ``FPM_DRAKE_BACKEND`` chooses, read once at import:
``numpy`` runs the reference, ``compiled`` the twins (an error if the core is
not built), unset the twins where the core is built and fresh, else the
reference, saying so in one line on stderr.
"""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

VARIABLE = "FPM_DRAKE_BACKEND"
CHOICES = ("numpy", "compiled")
SOURCES = Path(__file__).resolve().parents[2] / "src" / "fpm_core"
"""The C++ sources, where this is a source tree (an editable install)."""


def _load_core():
    """(the compiled module, None) or (None, why it cannot run)."""
    try:
        from fpm_drake.fpm import _core
    except ImportError as error:
        return None, f"the compiled core is not built ({error})"
    # An editable install whose sources changed since the build: the module
    # may no longer be what the sources say.
    built = Path(_core.__file__).stat().st_mtime
    if SOURCES.is_dir() and any(p.stat().st_mtime > built for p in SOURCES.iterdir()
                                if p.suffix in (".cpp", ".hpp")):
        return None, (f"the compiled core is older than {SOURCES} "
                      "(rebuild it: pip install -e .)")
    return _core, None


def _choose() -> tuple[str, str]:
    requested = os.environ.get(VARIABLE, "").strip().lower()
    if requested not in ("", *CHOICES):
        raise ValueError(f"{VARIABLE} must be one of {', '.join(CHOICES)} (or unset); "
                         f"got {requested!r}")
    if requested == "numpy":
        return "numpy", f"numpy ({VARIABLE}=numpy)"
    core, why_not = _load_core()
    if core is not None:
        return "compiled", f"compiled ({Path(core.__file__).name})"
    if requested == "compiled":
        raise ImportError(f"{VARIABLE}=compiled, but {why_not}")
    print(f"fpm_drake: {why_not}; running the numpy reference", file=sys.stderr)
    return "numpy", f"numpy ({why_not})"


BACKEND, _DESCRIPTION = _choose()


def backend() -> str:
    """The backend that runs: ``"numpy"`` or ``"compiled"``."""
    return BACKEND


def describe() -> str:
    """One line for a summary or ``--version``: the backend, and why."""
    return _DESCRIPTION


def kernel(reference):
    """Decorator: the numpy function ``reference`` has a compiled twin of the
    same name in :mod:`fpm_drake.fpm._compiled`.

    With the compiled backend the decorated name calls the twin (which runs
    the reference itself where its inputs leave the kernel's domain); with
    numpy it is the reference unchanged. Either way ``.reference`` is the
    numpy function."""
    reference.reference = reference
    if BACKEND != "compiled":
        return reference
    name = reference.__name__
    twin = None

    @functools.wraps(reference)
    def dispatched(*args, **kwargs):
        nonlocal twin
        if twin is None:  # bound on first use: the adapters import the reference modules
            from fpm_drake.fpm import _compiled
            twin = getattr(_compiled, name)
        return twin(*args, **kwargs)

    dispatched.reference = reference
    return dispatched
