"""Which implementation runs the per-step kernels: the numpy reference or the
compiled core.

The numpy functions of this package are the reference: readable, faithful to
the paper and what docs/design.md explains. Those marked with :func:`kernel`
have a twin in C++ (``src/fpm_core/``, built by ``pip install -e .`` as
``fpm_drake.fpm._core``; the adapters in :mod:`fpm_drake.fpm._compiled`) that
returns the same values bit for bit (``tests/test_compiled.py``).

The environment variable ``FPM_DRAKE_BACKEND`` chooses, read once at import:
``numpy`` runs the reference (the core is not even loaded), ``compiled`` the
twins (a :class:`~fpm_drake.fpm.validation.ParameterError` if the core is not
built, as is any other value), unset the twins where the core is
built and not older than its sources, else the reference. That last fallback
is said in one line on stderr, once per process, when a run or a decision
starts (:func:`note_fallback`) or ``fpm-drake --version`` is asked.
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
from pathlib import Path

from fpm_drake.fpm.validation import ParameterError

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


def _choose() -> tuple[str, str, bool]:
    """(backend, its description, whether the core is loaded)."""
    requested = os.environ.get(VARIABLE, "").strip().lower()
    if requested not in ("", *CHOICES):
        raise ParameterError(f"{VARIABLE} must be one of {', '.join(CHOICES)} (or unset); "
                         f"got {requested!r}")
    if requested == "numpy":
        return "numpy", f"numpy ({VARIABLE}=numpy)", False
    core, why_not = _load_core()
    if core is not None:
        return "compiled", f"compiled ({Path(core.__file__).name})", True
    if requested == "compiled":
        raise ParameterError(f"{VARIABLE}=compiled, but {why_not}")
    return "numpy", f"numpy ({why_not})", False


BACKEND, _DESCRIPTION, CORE_LOADED = _choose()
_FELL_BACK = BACKEND == "numpy" and VARIABLE not in os.environ
"""The reference runs because the core cannot, not because it was asked for."""
_noted = False


def backend() -> str:
    """The backend that runs: ``"numpy"`` or ``"compiled"``."""
    return BACKEND


def describe() -> str:
    """One line for ``--version``: the backend, and why."""
    global _noted
    _noted = True  # it says what note_fallback would
    if BACKEND == "numpy" and CORE_LOADED:
        return "numpy (switched to at run time)"
    return _DESCRIPTION


def note_fallback() -> None:
    """Where the numpy reference runs because the compiled core cannot (and
    ``FPM_DRAKE_BACKEND`` is unset), says so in one line on stderr, the first
    time it is called in this process; otherwise nothing."""
    global _noted
    if _FELL_BACK and not _noted:
        _noted = True
        print(f"fpm_drake: {_DESCRIPTION.removeprefix('numpy (')[:-1]}; "
              "running the numpy reference", file=sys.stderr)


@contextlib.contextmanager
def using(name: str):
    """Runs the block on backend ``name`` (``numpy``, or ``compiled`` where
    the core is loaded), then switches back: for a test that patches the
    reference's internals, or to compare both backends in one process."""
    global BACKEND
    if name not in CHOICES:
        raise ValueError(f"backend must be one of {', '.join(CHOICES)}; got {name!r}")
    if name == "compiled" and not CORE_LOADED:
        raise RuntimeError(f"the compiled backend is not loaded ({_DESCRIPTION})")
    previous, BACKEND = BACKEND, name
    try:
        yield
    finally:
        BACKEND = previous


def kernel(reference):
    """Decorator: the numpy function ``reference`` has a compiled twin of the
    same name in :mod:`fpm_drake.fpm._compiled`.

    Where the core is loaded the decorated name calls the twin while the
    backend is ``compiled`` (the twin runs the reference itself where its
    inputs leave the kernel's domain) and the reference under :func:`using`
    ``("numpy")``; where it is not, the name is the reference unchanged.
    Either way ``.reference`` is the numpy function."""
    reference.reference = reference
    if not CORE_LOADED:
        return reference
    name = reference.__name__
    twin = None

    @functools.wraps(reference)
    def dispatched(*args, **kwargs):
        nonlocal twin
        if BACKEND != "compiled":
            return reference(*args, **kwargs)
        if twin is None:  # bound on first use: the adapters import the reference modules
            from fpm_drake.fpm import _compiled
            twin = getattr(_compiled, name)
        return twin(*args, **kwargs)

    dispatched.reference = reference
    return dispatched
