"""The ``fpm-drake`` command (also ``python -m fpm_drake``).

The command line's modules import Drake, which takes a moment. A Ctrl-C in that
moment is held until the import is done (inside a compiled module's import it
would surface as an ImportError), then it is one line and exit status 130, like
a Ctrl-C later (:func:`fpm_drake.cli.main`); a bad ``FPM_DRAKE_BACKEND``, read
as the kernels load, is one line and exit status 2.
"""

import signal
import sys

from fpm_drake.fpm.validation import ParameterError


def main(argv=None) -> int:
    """Imports the command line and runs it (:func:`fpm_drake.cli.main`)."""
    pressed = []
    previous = signal.signal(signal.SIGINT, lambda number, frame: pressed.append(number))
    try:
        from fpm_drake.cli import main as run
    except ParameterError as error:  # e.g. FPM_DRAKE_BACKEND, read when the kernels load
        print(f"fpm-drake: error: {error}", file=sys.stderr)
        return 2
    finally:
        signal.signal(signal.SIGINT, previous)
    if pressed:
        print("fpm-drake: interrupted while starting; nothing was written", file=sys.stderr)
        return 130
    return run(argv)


if __name__ == "__main__":
    sys.exit(main())
