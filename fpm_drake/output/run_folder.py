"""Folders the tool owns: which it may write into, locking, and replacing a run.

A run folder (or a suite folder) is *owned* by fpm_drake when it holds the
marker folder ``.fpm-drake/`` with a manifest that lists every file the tool
wrote there, and nothing else lies beside them. The tool writes only into a
folder that does not exist yet, an empty folder, or a folder it owns; it
replaces only the files its manifest lists. It refuses, before any work, the
working directory, the home folder, the file system's root, the scenario's
own folder and every folder that contains one of them; a folder that holds a
file it did not write, or another run; and a folder inside another run.

The lock (``.fpm-drake/lock``, an ``flock``, released by the kernel when the
process ends) and the staging folder (``.fpm-drake/staging/``) live inside
the output folder: nothing is written beside it, a symlink to the folder locks
the same target, and the names stay short whatever the folder's name. A new
run is written into the staging folder and moved in file by file, each by an
atomic rename; the manifest says whether the files form a complete run.

Folders written before manifests existed are recognised by their contents
(only the file names the tool writes, and a summary).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from fpm_drake.output import atomic

MARKER = ".fpm-drake"
"""The tool's folder inside every folder it owns."""
MANIFEST = "manifest.json"
LOCK = "lock"
STAGING = "staging"
RUN = "run"
SUITE = "suite"
KINDS = (RUN, SUITE)

RUN_FILES = ("trajectory.csv", "trajectory.npz", "summary.json", "scenario.yaml",
             "replay.html", "trajectory.png", "time_series.png", "decision.png",
             "comparison.png")
"""The files a run folder of an earlier version could hold."""
SUITE_FILES = ("results.csv", "aggregates.csv", "gap_sweep.md", "gap_sweep.png", "runs")
"""The entries a suite folder of an earlier version could hold."""
SHOWN = 3
"""How many offending entries a refusal names."""


class RunFolderError(OSError):
    """A folder cannot be written or read as asked (one line naming it)."""


@dataclass
class Manifest:
    """What the tool wrote into a folder it owns.

    Attributes:
        kind: "run" (one run's files) or "suite" (a batch suite's tables and
            its ``runs/`` folder).
        files: the entries the tool wrote (names inside the folder).
        complete: the files form a finished run (False while a run is being
            written or replaced).
    """

    kind: str
    files: list = field(default_factory=list)
    complete: bool = False


def read_manifest(folder) -> Manifest | None:
    """The manifest of ``folder``, or None where there is none or it is not
    one the tool wrote (then the folder is not owned)."""
    path = Path(folder) / MARKER / MANIFEST
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not (isinstance(data, dict) and data.get("kind") in KINDS
            and isinstance(data.get("files"), list)
            and all(isinstance(name, str) and name and "/" not in name
                    for name in data["files"])):
        return None
    return Manifest(data["kind"], list(data["files"]), bool(data.get("complete", False)))


def write_manifest(folder, manifest: Manifest) -> None:
    atomic.write_text(Path(folder) / MARKER / MANIFEST,
                      json.dumps({"tool": "fpm_drake", "kind": manifest.kind,
                                  "files": sorted(set(manifest.files)),
                                  "complete": manifest.complete}, indent=1) + "\n")


def _is_temporary(name: str) -> bool:
    """A temporary file of an atomic write (:mod:`~fpm_drake.output.atomic`),
    left behind by a process that was killed while it wrote."""
    return name.startswith(atomic.TEMPORARY_PREFIX) and name.endswith(atomic.TEMPORARY_SUFFIX)


def _entries(folder: Path) -> list[str]:
    return sorted(name for name in os.listdir(folder)
                  if name != MARKER and not _is_temporary(name))


def _legacy_manifest(folder: Path, kind: str, entries: list[str]) -> Manifest | None:
    """The manifest an earlier version's folder would have had: only the
    names that version wrote, and its summary or results table."""
    names, evidence = (RUN_FILES, "summary.json") if kind == RUN else (SUITE_FILES,
                                                                       "results.csv")
    if evidence not in entries or not set(entries) <= set(names):
        return None
    if kind == RUN:  # the names alone could be anyone's: the summary must be ours
        try:
            summary = json.loads((folder / evidence).read_text())
        except (OSError, UnicodeDecodeError, ValueError):
            return None
        if not (isinstance(summary, dict) and {"scenario", "outcome"} <= set(summary)):
            return None
    return Manifest(kind, entries, complete=True)


def _shown(folder: Path, names) -> str:
    names = list(names)
    more = f" and {len(names) - SHOWN} more" if len(names) > SHOWN else ""
    return ", ".join(str(folder / name) for name in names[:SHOWN]) + more


def ownership(folder, kind: str, marker_just_made: bool = False) -> Manifest | str:
    """The manifest of an existing folder the tool may write a ``kind`` into
    (an empty folder gets a fresh one), or a sentence saying why not
    (``marker_just_made``: the caller made the folder's marker a moment ago,
    under its lock, so an earlier version's folder is judged by its files)."""
    folder = Path(folder)
    if (folder / MARKER).is_symlink() or (
            os.path.lexists(folder / MARKER) and not (folder / MARKER).is_dir()):
        return f"{folder}: its {MARKER} is not a folder of its own (a link or a file); " \
               f"choose another folder"
    entries = _entries(folder)
    nested = [name for name in entries if (folder / name / MARKER).is_dir()]
    manifest = read_manifest(folder)
    if manifest is None and (folder / MARKER).exists() and entries and not marker_just_made:
        return f"{folder}: its {MARKER}/{MANIFEST} is missing or damaged, so it is not known " \
               f"which files fpm-drake wrote there; choose another folder"
    if manifest is None:
        manifest = (Manifest(kind) if not entries
                    else _legacy_manifest(folder, kind, entries))
    if manifest is not None and manifest.kind != kind:
        what = "a suite folder of fpm-drake batch" if manifest.kind == SUITE else "a run folder"
        return f"{folder} is {what}; a {kind} is not written over it: choose another folder"
    owned = set(manifest.files) if manifest is not None else set()
    foreign = [name for name in entries if name not in owned]
    runs = [name for name in foreign if name in nested]
    if runs:
        return f"{folder} holds other runs ({_shown(folder, runs)}); give each run a folder " \
               f"of its own"
    if foreign:
        return f"{folder} holds files fpm-drake did not write ({_shown(folder, foreign)}); " \
               f"it writes only into a new or empty folder or one it wrote itself"
    return manifest


def protected_folders(*extra) -> list[Path]:
    """Folders no output may be, or contain: the working directory, the home
    folder, the root, and ``extra`` (e.g. the scenario file's folder)."""
    folders = [Path.cwd(), Path.home(), Path(Path.cwd().anchor or "/")]
    folders += [Path(p) for p in extra if p is not None]
    return [p.resolve() for p in folders]


def _describe(protected: Path) -> str:
    if protected == Path.cwd().resolve():
        return "the working directory"
    if protected == Path.home().resolve():
        return "the home folder"
    if protected.parent == protected:
        return "the file system's root"
    return f"the folder {protected}"


def check_target(folder, kind: str = RUN, protected=(), inside_others: bool = False) -> Path:
    """Raises RunFolderError (one line) unless a ``kind`` may be written at
    ``folder``; returns it. Nothing is created.

    Args:
        folder: the output folder asked for.
        kind: "run" or "suite".
        protected: folders it may neither be nor contain (besides the working
            directory, the home folder and the root); None: no such check (a
            run folder the tool wrote, redrawn where it is).
        inside_others: it may lie inside another folder the tool owns (a
            suite writes its runs inside its own folder).
    """
    text = str(folder)
    if not text.strip():
        raise RunFolderError("the output folder is empty; give a folder name")
    folder = Path(folder)
    if folder.is_symlink() and not folder.exists():
        raise RunFolderError(f"{folder} is a symbolic link to {os.readlink(folder)}, which "
                             f"does not exist")
    for ancestor in [folder, *folder.parents]:
        if ancestor.exists() and not ancestor.is_dir():
            raise RunFolderError(f"{folder}: {ancestor} is a file, not a folder")
    resolved = folder.resolve()
    for place in [] if protected is None else protected_folders(*protected):
        if resolved == place or resolved in place.parents:
            where = "is" if resolved == place else "contains"
            raise RunFolderError(f"{folder} {where} {_describe(place)}; fpm-drake writes a "
                                 f"{kind} only into a folder of its own: choose a new one")
    if not inside_others:
        for ancestor in resolved.parents:
            if (ancestor / MARKER).is_dir():
                raise RunFolderError(f"{folder} lies inside {ancestor}, a folder fpm-drake "
                                     f"wrote; choose a folder outside it")
    if resolved.is_dir():
        verdict = ownership(resolved, kind)
        if isinstance(verdict, str):
            raise RunFolderError(verdict)
    existing = next(a for a in [resolved, *resolved.parents] if a.exists())
    if not os.access(existing, os.W_OK | os.X_OK):
        raise RunFolderError(f"{folder}: cannot be written ({existing} is not writable)")
    return folder


class OwnedFolder:
    """An output folder held for one run or suite: checked, locked, and
    written only through this object.

    Entering checks the folder (:func:`check_target`), creates it if needed,
    takes its lock (another process writing there is refused with its pid),
    and checks it again under the lock. :meth:`staged` writes a new set of
    files and moves it in; :meth:`add` records a file written in place. On
    leaving, a folder this object created and nothing was committed to is
    removed again, so an interrupted first run leaves nothing behind.
    """

    def __init__(self, folder, kind: str = RUN, protected=(), inside_others: bool = False):
        self.folder = Path(folder)
        self.kind = kind
        self._protected = None if protected is None else tuple(protected)
        self._inside_others = inside_others
        self._lock = None
        self._created = []
        self._marker_created = False
        self.committed = False
        self.manifest: Manifest | None = None

    @property
    def marker(self) -> Path:
        return self.folder / MARKER

    def __enter__(self) -> OwnedFolder:
        check_target(self.folder, self.kind, self._protected, self._inside_others)
        missing = [a for a in [self.folder, *self.folder.parents] if not a.exists()]
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            self._created = missing[::-1]
            if self.marker.is_symlink():
                raise RunFolderError(f"{self.folder}: its {MARKER} is a link; choose another "
                                     f"folder")
            self._marker_created = not self.marker.exists()
            self.marker.mkdir(exist_ok=True)
            self._take_lock()
            verdict = ownership(self.folder, self.kind, marker_just_made=self._marker_created)
            if isinstance(verdict, str):
                raise RunFolderError(verdict)
            self.manifest = verdict
            if read_manifest(self.folder) is None:
                write_manifest(self.folder, self.manifest)
            for name in os.listdir(self.folder):  # under the lock: no writer is alive
                if _is_temporary(name) and (self.folder / name).is_file():
                    (self.folder / name).unlink()
        except RunFolderError:
            self._release(keep=False)
            raise
        except OSError as error:
            self._release(keep=False)
            raise RunFolderError(f"{self.folder}: cannot be written "
                                 f"({error.strerror or error})") from None
        except BaseException:
            self._release(keep=False)
            raise
        return self

    def _take_lock(self) -> None:
        path = self.marker / LOCK
        descriptor = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(descriptor, 32, 0).decode(errors="replace").strip() or "?"
            os.close(descriptor)
            raise RunFolderError(f"{self.folder} is in use by process {holder} (another "
                                 f"fpm-drake run writes there)") from None
        os.ftruncate(descriptor, 0)
        os.pwrite(descriptor, str(os.getpid()).encode(), 0)
        self._lock = descriptor

    def __exit__(self, kind, value, traceback) -> None:
        self._release(keep=self.committed or self.manifest is None or bool(self.manifest.files))

    def _release(self, keep: bool) -> None:
        with contextlib.suppress(OSError):
            shutil.rmtree(self.marker / STAGING)
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None
        if keep:
            return
        # Nothing of a run was kept: undo what this object made (only the
        # marker and empty folders it created).
        if self._marker_created:
            shutil.rmtree(self.marker, ignore_errors=True)
        for made in reversed(self._created):
            with contextlib.suppress(OSError):
                made.rmdir()

    @contextlib.contextmanager
    def staged(self):
        """Yields an empty staging folder; on a clean exit its files replace
        the folder's (the ones the manifest lists that the new set lacks are
        removed; nothing the tool did not write is touched); on an exception
        the staging folder is removed and the folder is left as it was."""
        staging = self.marker / STAGING
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir()
        try:
            yield staging
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        self._commit(staging)

    def _commit(self, staging: Path) -> None:
        new = sorted(os.listdir(staging))
        clash = [name for name in new if name not in self.manifest.files
                 and os.path.lexists(self.folder / name)]
        if clash:
            raise RunFolderError(f"{self.folder} now holds files fpm-drake did not write "
                                 f"({_shown(self.folder, clash)}); the new run was not moved in")
        old = list(self.manifest.files)
        write_manifest(self.folder, Manifest(self.kind, sorted(set(old) | set(new)), False))
        for name in new:
            target = self.folder / name
            if target.is_dir() and not target.is_symlink():
                shutil.rmtree(target)
            os.replace(staging / name, target)
        for name in sorted(set(old) - set(new)):
            path = self.folder / name
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path, ignore_errors=True)
            else:
                with contextlib.suppress(FileNotFoundError):
                    path.unlink()
        self.manifest = Manifest(self.kind, new, complete=True)
        write_manifest(self.folder, self.manifest)
        shutil.rmtree(staging, ignore_errors=True)
        self.committed = True

    def may_write(self, name: str) -> Path:
        """The path of ``name`` in the folder, if the tool may write it there
        (it is not there yet, or the manifest lists it); else RunFolderError."""
        path = self.folder / name
        if os.path.lexists(path) and name not in self.manifest.files:
            raise RunFolderError(f"{path} exists and fpm-drake did not write it; it is not "
                                 f"overwritten")
        return path

    def add(self, *names: str) -> None:
        """Records files written in place (atomically, through
        :meth:`may_write`) in the manifest."""
        self.manifest = Manifest(self.kind, sorted(set(self.manifest.files) | set(names)),
                                 self.manifest.complete)
        write_manifest(self.folder, self.manifest)
        self.committed = True


def is_complete_run(folder) -> bool:
    """The folder holds a finished run the tool wrote (a complete manifest,
    or an earlier version's folder with its summary)."""
    folder = Path(folder)
    if not folder.is_dir():
        return False
    manifest = read_manifest(folder)
    if manifest is None:
        if (folder / MARKER).exists():
            return False
        manifest = _legacy_manifest(folder, RUN, _entries(folder))
    return manifest is not None and manifest.kind == RUN and manifest.complete


REPLAY_MARK = "<!-- written by fpm-drake: an offline replay -->"
"""The first line of every replay page the tool writes (how it knows a page
elsewhere, given by ``--html``, is its own to overwrite)."""


def is_own_replay(path) -> bool:
    """The file at ``path`` begins with :data:`REPLAY_MARK`."""
    try:
        with open(path, "rb") as handle:
            return handle.read(len(REPLAY_MARK)).decode(errors="replace") == REPLAY_MARK
    except OSError:
        return False


def check_file_target(path, what: str, is_ours, protected=()) -> Path:
    """Raises RunFolderError (one line) unless the tool may write the file
    ``path`` (``what`` names the option, e.g. "--html"): not a folder, not a
    device or other special file, not a file it did not write (``is_ours``
    decides), not among ``protected`` (e.g. the scenario file), not inside a
    folder it owns, in a writable folder. Nothing is created."""
    if not str(path).strip():
        raise RunFolderError(f"{what} is empty; give a file name")
    path = Path(path)
    if path.is_symlink() and not path.exists():
        raise RunFolderError(f"{what} {path} is a symbolic link to {os.readlink(path)}, which "
                             f"does not exist")
    for ancestor in path.parents:
        if ancestor.exists() and not ancestor.is_dir():
            raise RunFolderError(f"{what} {path}: {ancestor} is a file, not a folder")
    if path.is_dir():
        raise RunFolderError(f"{what} {path} is a folder; give a file name")
    resolved = path.resolve()
    if any(resolved == Path(p).resolve() for p in protected):
        raise RunFolderError(f"{what} {path} is an input of this run; it is not overwritten")
    if path.exists():
        if not path.is_file():
            raise RunFolderError(f"{what} {path} is not a regular file (a device or a pipe)")
        if not is_ours(path):
            raise RunFolderError(f"{what} {path} exists and fpm-drake did not write it; it is "
                                 f"not overwritten (remove it or choose another name)")
    for ancestor in resolved.parents:
        if (ancestor / MARKER).is_dir():
            raise RunFolderError(f"{what} {path} lies inside {ancestor}, a folder fpm-drake "
                                 f"wrote; choose a place outside it")
    existing = next(a for a in resolved.parents if a.exists())
    try:  # access() says yes to root on /proc: only a file made and removed tells
        descriptor, probe = tempfile.mkstemp(prefix=atomic.TEMPORARY_PREFIX,
                                             suffix=atomic.TEMPORARY_SUFFIX, dir=existing)
        os.close(descriptor)
        os.unlink(probe)
    except OSError as error:
        raise RunFolderError(f"{what} {path}: cannot be written in {existing} "
                             f"({error.strerror or error})") from None
    return path
