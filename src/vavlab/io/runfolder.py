"""Output folders of a run: checked first, locked while in use, marked until complete.

One mechanism for every command that writes a folder (``simulate``, ``train``, ``extract``,
``reproduce``): :func:`run_folder` is a context manager that

1. checks the folder before any work (:func:`check_out_dir`): not an existing file, its
   parents can hold a folder, and it can be written to (a probe file is created and
   removed, so a read-only file system or a folder without write permission is found even
   where ``os.access`` cannot tell, e.g. for root);
2. takes a lock file (``.vavlab.lock``, created with ``O_EXCL``, holding the process id and
   host) and refuses a second run into a busy folder; a lock left by a process that no
   longer runs on this host is stale and taken over;
3. writes an ``INCOMPLETE`` marker (what runs, since when) before the run and removes it
   only when the run returns normally; a failed or interrupted run leaves it, with the
   reason in ``.vavlab-run.json`` (``status``: ``running``, ``failed``, ``interrupted``,
   ``complete``);
4. with ``clean=True`` (the default) empties the folder of every entry an earlier vavlab
   run wrote before the new run starts, so old and new results are never mixed. Entries
   that were in the folder before vavlab first used it are recorded in ``.vavlab-run.json``
   (``foreign``) and never touched; ``keep`` names entries a resumable run carries over
   (e.g. training checkpoints).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import socket
import tempfile
from collections.abc import Iterator, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from vavlab.errors import ConfigError
from vavlab.io.results import write_json_atomic, write_text_atomic

#: Lock file; present while a run writes the folder.
LOCK = ".vavlab.lock"
#: Marker of a run that has not completed (failed, interrupted or still running).
INCOMPLETE = "INCOMPLETE"
#: The folder's run record: status, command, entries that are not vavlab's.
STATE = ".vavlab-run.json"
_OWN = frozenset({LOCK, INCOMPLETE, STATE})


class BusyFolderError(ConfigError):
    """Another live vavlab process holds the folder's lock."""


def check_out_dir(path: str | os.PathLike[str], *, option: str = "--out", create: bool = True) -> Path:
    """Create the output folder ``path`` if needed and check that it can be written.

    With ``create=False`` nothing is left behind: a folder that does not exist yet is
    checked by writing a probe file into its nearest existing parent.

    Raises
    ------
    ConfigError
        ``path`` is an existing file, a parent is a file, or the folder cannot be created or
        written (permission, read-only file system); the message names the fix.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ConfigError(
            f"{option} {p} is an existing file, not a folder. "
            f"Fix: give a folder path (new or existing), e.g. {option} {p.parent / (p.stem + '_results')}"
        )
    anc = p.absolute()
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise ConfigError(
            f"{option} {p} cannot be created: {anc} is a file, not a folder. "
            "Fix: give a folder path whose parents are folders"
        )
    try:
        if create:
            p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".vavlab-write-probe.", dir=p if p.is_dir() else anc)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        why = exc.strerror or str(exc)
        if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
            fix = "choose a folder you can write to (or change its permissions)"
        else:
            fix = "choose another folder"
        raise ConfigError(f"{option} {p} is not writable ({why}). Fix: {fix}") from None
    return p


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def _acquire_lock(folder: Path, command: str) -> Path:
    lock = folder / LOCK
    record = {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "command": command,
        "started_utc": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                held = json.loads(lock.read_text(encoding="utf-8"))
                pid, host = int(held["pid"]), str(held.get("host", ""))
            except (OSError, ValueError, KeyError, TypeError):
                held, pid, host = {}, -1, ""
            if pid > 0 and (host != socket.gethostname() or _pid_alive(pid)):
                raise BusyFolderError(
                    f"{folder} is in use by another vavlab run ({held.get('command', '?')}, pid {pid} on "
                    f"{host or '?'}, since {held.get('started_utc', '?')}). Fix: wait for it to finish, or "
                    f"choose another --out; if no such run exists, delete {lock}"
                ) from None
            lock.unlink(missing_ok=True)  # stale: its process is gone
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(record, fh)
        return lock
    raise BusyFolderError(f"could not take the lock {lock}. Fix: retry, or delete {lock}")


def _read_state(folder: Path) -> dict[str, Any] | None:
    try:
        data = json.loads((folder / STATE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)


def folder_status(path: str | os.PathLike[str]) -> str | None:
    """``status`` of the last run into ``path`` (None when vavlab has not run there)."""
    state = _read_state(Path(path))
    return None if state is None else str(state.get("status"))


@contextlib.contextmanager
def run_folder(
    path: str | os.PathLike[str],
    *,
    command: str,
    clean: bool = True,
    keep: Sequence[str] = (),
    inputs: Sequence[str | os.PathLike[str] | None] = (),
) -> Iterator[Path]:
    """Check, lock and mark the output folder ``path`` for one run (see the module docstring).

    Parameters
    ----------
    path : path
        The output folder (created).
    command : str
        What runs (recorded in the lock, the marker and the run record).
    clean : bool
        Remove what earlier vavlab runs wrote before this one starts.
    keep : sequence of str
        Entry names kept by ``clean`` (what a resumed run continues from).
    inputs : sequence of paths
        The run's input files: one that ``clean`` would remove (an earlier run's output in
        this folder, e.g. the ``rules.json`` of ``vavlab extract --out`` the same folder) is
        refused before anything is removed.

    Raises
    ------
    ConfigError
        The folder cannot be used (:func:`check_out_dir`).
    BusyFolderError
        Another live vavlab run holds the lock.
    """
    out = check_out_dir(path)
    lock = _acquire_lock(out, command)
    try:
        state = _read_state(out)
        if state is None:
            foreign = sorted(n for n in os.listdir(out) if n not in _OWN)
        else:
            foreign = [str(n) for n in state.get("foreign", [])]
        if clean:
            spare = set(foreign) | _OWN | set(keep)
            root = out.resolve()
            for item in inputs:
                if item is None:
                    continue
                src = Path(item).resolve()
                if src.is_relative_to(root) and src != root and src.relative_to(root).parts[0] not in spare:
                    raise ConfigError(
                        f"the input {item} is an earlier run's output inside the output folder {out}, which "
                        "this run empties first. Fix: choose another --out (or move the input out of it)"
                    )
            for name in os.listdir(out):
                if name not in spare:
                    _remove(out / name)
        started = datetime.now(UTC).isoformat(timespec="seconds")
        record: dict[str, Any] = {
            "status": "running",
            "command": command,
            "pid": os.getpid(),
            "started_utc": started,
            "foreign": foreign,
        }
        write_text_atomic(
            out / INCOMPLETE,
            f"vavlab {command} started writing this folder at {started} and has not completed.\n"
            "Its files are not a finished result. Rerun the command to redo it from a clean folder.\n",
        )
        write_json_atomic(out / STATE, record)
        try:
            yield out
        except BaseException as exc:
            interrupted = isinstance(exc, KeyboardInterrupt)
            record.update(
                status="interrupted" if interrupted else "failed",
                error=f"{type(exc).__name__}: {exc}"[:2000],
                ended_utc=datetime.now(UTC).isoformat(timespec="seconds"),
            )
            with contextlib.suppress(OSError):
                write_json_atomic(out / STATE, record)
            raise
        record.update(status="complete", ended_utc=datetime.now(UTC).isoformat(timespec="seconds"))
        write_json_atomic(out / STATE, record)
        (out / INCOMPLETE).unlink(missing_ok=True)
    finally:
        lock.unlink(missing_ok=True)
