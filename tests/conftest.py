"""Test configuration: a non-interactive matplotlib backend for every test, and
the ``refuse`` fixture: the command line run in this process must refuse in
one line, exit status 2."""

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def refuse(capsys):
    """``refuse(*args, needles=())``: runs ``fpm-drake *args`` in this process
    and asserts one line naming each needle, exit status 2; returns the line."""
    from fpm_drake import cli

    def run(*args, needles=()):
        capsys.readouterr()
        code = cli.main([str(a) for a in args])
        err = capsys.readouterr().err
        lines = [line for line in err.splitlines() if line.strip()]
        assert code == 2, err
        assert len(lines) == 1 and lines[0].startswith("fpm-drake: error:"), err
        assert len(lines[0]) < 400, lines[0]
        for needle in needles:
            assert needle in lines[0], (needle, lines[0])
        return lines[0]

    return run
