"""Every file a ttbot job writes goes through here: written to a temporary file in the same
folder, fsynced, renamed over its final name, and the folder fsynced, so that a reader, a crash
or a SIGKILL sees the old file or the new one, never half of one, and the rename itself survives
a power cut.

Temporary names are ``.<name>.<pid>.ttbot-tmp``: hidden, with a suffix no result has, so a glob
for results (``*.npz``, ``*.json``) never picks one up. A killed job leaves its temporary file
behind; :func:`clean_temps` (called by the jobs when they start or resume) removes those whose
writer is no longer running.

    write_bytes(path, data)       write_text(path, text)       write_json(path, obj)
    write_npz(path, **arrays)     with replacing(path) as tmp: <a tool writes the file tmp>
"""

from __future__ import annotations

import contextlib
import io
import json
import os
from glob import escape as glob_escape
from pathlib import Path
from typing import Iterator, List, Union


PathLike = Union[str, Path]
TEMP_SUFFIX = ".ttbot-tmp"


def temp_name(path: PathLike, pid: int = 0) -> Path:
    """The temporary file's name beside `path` for process `pid` (default: this one)."""
    path = Path(path)
    return path.with_name(f".{path.name}.{pid or os.getpid()}{TEMP_SUFFIX}")


def is_temp(path: PathLike) -> bool:
    return Path(path).name.endswith(TEMP_SUFFIX)


def fsync_dir(directory: PathLike) -> None:
    """Makes a rename in `directory` durable (POSIX: the entry lives in the folder's data)."""
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _commit(tmp: Path, path: Path) -> None:
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, path)
    fsync_dir(path.parent)


@contextlib.contextmanager
def replacing(path: PathLike, suffix: str = "") -> Iterator[Path]:
    """Yields a temporary path for a tool that writes files by name (OpenCV, a C++ saver); when
    the block ends normally the file is fsynced and renamed to `path`, else it is removed.
    `suffix` ends the temporary name for tools that pick the format from it (``.mp4``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(path)
    tmp = temp_name(path)
    if suffix:
        tmp = tmp.with_name(tmp.name[: -len(TEMP_SUFFIX)] + TEMP_SUFFIX + suffix)
    try:
        yield tmp
        _commit(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_bytes(path: PathLike, data: bytes) -> Path:
    """Writes `data` to `path` atomically, creating its folder."""
    path = Path(path)
    with replacing(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
    return path


def write_text(path: PathLike, text: str) -> Path:
    return write_bytes(path, text.encode())


def write_json(path: PathLike, obj, indent: int = 2, sort_keys: bool = False) -> Path:
    """`obj` as JSON with a final newline, atomically."""
    return write_text(path, json.dumps(obj, indent=indent, sort_keys=sort_keys) + "\n")


def write_npz(path: PathLike, **arrays) -> Path:
    """``np.savez`` into memory, then atomically to `path` (np.savez stamps the time into its zip
    members: a job that needs identical bytes uses ttbot.dataset.table.to_bytes instead)."""
    import numpy as np

    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return write_bytes(path, buf.getvalue())


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_dead(candidates) -> List[Path]:
    removed = []
    for p in sorted(candidates):
        parts = p.name.split(TEMP_SUFFIX)[0].rsplit(".", 1)
        pid = int(parts[1]) if len(parts) == 2 and parts[1].isdigit() else 0
        if p.is_file() and not (pid and _pid_alive(pid)):
            p.unlink(missing_ok=True)
            removed.append(p)
    return removed


def clean_temps(directory: PathLike) -> List[Path]:
    """Removes the temporary files under `directory` (recursively) left by writers that are no
    longer running (a killed job); returns them. A live writer's file is left alone."""
    directory = Path(directory)
    return _remove_dead(directory.rglob(f"*{TEMP_SUFFIX}*")) if directory.is_dir() else []


def clean_stale(path: PathLike) -> List[Path]:
    """Removes the dead writers' temporary files of `path` alone (every atomic write of `path`
    does this first, so a rerun of a killed single-file job leaves nothing behind)."""
    path = Path(path)
    if not path.parent.is_dir():
        return []
    return _remove_dead(path.parent.glob(f".{glob_escape(path.name)}.*{TEMP_SUFFIX}*"))
