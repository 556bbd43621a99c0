"""Atomic file writes: a temporary file beside the target, renamed into place.

An interrupted write (Ctrl-C, a full disk, a crash) leaves the earlier file
as it was and no partial file under the target's name. The temporary name is
short (``.fpm-XXXXXXXX.tmp``) whatever the target's name, so it is legal
wherever the target is.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

TEMPORARY_PREFIX = ".fpm-"
TEMPORARY_SUFFIX = ".tmp"


def _file_mode(path: Path) -> int:
    """The permissions the file gets: the file's before, or those a plain
    ``open`` would give under the process's umask (``mkstemp`` makes 0600)."""
    try:
        return path.stat().st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


@contextlib.contextmanager
def atomic_file(path, mode: str = "w", **open_kwargs):
    """Yields a file object open on a temporary file in ``path``'s folder; on
    a clean exit it is flushed, synced and renamed onto ``path``, on any
    exception (KeyboardInterrupt included) it is removed."""
    path = Path(path)
    descriptor, temporary = tempfile.mkstemp(prefix=TEMPORARY_PREFIX, suffix=TEMPORARY_SUFFIX,
                                             dir=path.parent)
    try:
        os.fchmod(descriptor, _file_mode(path))
        with os.fdopen(descriptor, mode, **open_kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def write_text(path, text: str) -> Path:
    """Writes ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_file(path, "w", encoding="utf-8") as handle:
        handle.write(text)
    return Path(path)


def write_bytes(path, data: bytes) -> Path:
    """Writes ``data`` to ``path`` atomically."""
    with atomic_file(path, "wb") as handle:
        handle.write(data)
    return Path(path)


def save_figure(figure, path, **savefig_kwargs) -> Path:
    """``figure.savefig`` to ``path`` atomically (the format from its suffix)."""
    path = Path(path)
    with atomic_file(path, "wb") as handle:
        figure.savefig(handle, format=path.suffix.lstrip(".") or "png", **savefig_kwargs)
    return path
