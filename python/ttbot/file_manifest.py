"""The manifest a long job keeps of the files it has finished: their SHA-256 and size, so that a
checker (``ttbot manifest check``) can tell, after any crash, that what is on disk is complete.

A job writes each result atomically (ttbot.atomic_io), then records it here; the manifest is
itself written atomically after the files it lists, so at every moment it lists only complete
files. A job that writes into a folder keeps ``DIR/manifest.json``; one that writes a single
file OUT keeps ``OUT.manifest.json`` beside it. The format:

    {"format": 1, "files": {"<path relative to the manifest's folder>": {"sha256": "...", "size": N}}}

The data sets' manifest (ttbot.dataset.manifest) shares the name and the "files" key, with the
SHA-256 alone as each entry; the checker reads both.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import sys
from pathlib import Path
from typing import Dict, Iterable, Iterator, List, Optional, Union

from ttbot import atomic_io

PathLike = Union[str, Path]
DIR_NAME = "manifest.json"
FILE_SUFFIX = ".manifest.json"
FORMAT = 1


class ManifestError(ValueError):
    """Files that do not match their manifest; the text names each."""


def sha256_file(path: PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def manifest_path(target: PathLike) -> Path:
    """The manifest of `target`: DIR/manifest.json for a folder, OUT.manifest.json for a file
    (or `target` itself when it is a manifest)."""
    target = Path(target)
    if target.is_dir():
        return target / DIR_NAME
    if target.name.endswith(FILE_SUFFIX) or target.name == DIR_NAME:
        return target
    return target.with_name(target.name + FILE_SUFFIX)


def read(path: PathLike) -> dict:
    p = Path(path)
    try:
        m = json.loads(p.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{p}: no manifest") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ManifestError(f"{p}: not valid JSON: {e}") from None
    if not isinstance(m, dict) or not isinstance(m.get("files"), dict):
        raise ManifestError(f"{p}: not a manifest (no 'files' mapping)")
    return m


def record(target: PathLike, files: Iterable[PathLike]) -> Path:
    """Adds (or refreshes) `files` in `target`'s manifest, which is written atomically after
    them; files already listed stay. Each file must be complete on disk already."""
    mpath = manifest_path(target)
    base = mpath.parent
    m = read(mpath) if mpath.is_file() else {"format": FORMAT, "files": {}}
    for f in files:
        m["files"][_name(base, f)] = {"sha256": sha256_file(f), "size": Path(f).stat().st_size}
    m["files"] = dict(sorted(m["files"].items()))
    atomic_io.write_json(mpath, m, sort_keys=True)
    return mpath


def _name(base: Path, f: PathLike) -> str:
    """`f` (absolute, or relative to the working folder as a job's arguments are) as the
    manifest names it: relative to the manifest's folder."""
    return Path(f).resolve().relative_to(base.resolve()).as_posix()


def forget(target: PathLike, files: Optional[Iterable[PathLike]] = None) -> None:
    """Drops `files` (default: every file) from `target`'s manifest, before a job replaces them."""
    mpath = manifest_path(target)
    if not mpath.is_file():
        return
    m = read(mpath)
    names = list(m["files"]) if files is None else [_name(mpath.parent, f) for f in files]
    if any(n in m["files"] for n in names):
        m["files"] = {k: v for k, v in m["files"].items() if k not in names}
        atomic_io.write_json(mpath, m, sort_keys=True)


@contextlib.contextmanager
def updating(target: PathLike, files: Optional[Iterable[PathLike]] = None) -> Iterator[List[PathLike]]:
    """Around a block that (re)writes files: their entries are dropped from the manifest first
    and recorded after the block, so the manifest never lists a file while it is replaced. The
    files: `files`; by default `target` itself for a single output file, or every listed file for
    a folder. The block may append more to the list it is given (names known only once written).

        with file_manifest.updating(args.out):
            model.save(args.out)
    """
    target = Path(target)
    mpath = manifest_path(target)
    if files is None:
        files = [] if mpath.parent == target else [target]
        if not files:
            forget(target)
    files = list(files)
    forget(target, files)
    written: List[PathLike] = list(files)
    yield written
    record(target, written)


def _entry_problem(mpath: Path, name: str, want) -> Optional[str]:
    f = mpath.parent / name
    digest, size = (want, None) if isinstance(want, str) else (want.get("sha256"), want.get("size"))
    if not f.is_file():
        return f"{f}: missing (listed in {mpath.name})"
    if size is not None and f.stat().st_size != size:
        return f"{f}: {f.stat().st_size} bytes, {mpath.name} says {size}"
    if sha256_file(f) != digest:
        return f"{f}: sha256 differs from {mpath.name}'s"
    return None


def problems(target: PathLike) -> List[str]:
    """What is wrong with the files `target`'s manifest lists: each missing, resized or changed
    file, named. Empty when every one matches."""
    mpath = manifest_path(target)
    found = (_entry_problem(mpath, name, want) for name, want in read(mpath)["files"].items())
    return [p for p in found if p]


def check(target: PathLike) -> Dict[str, object]:
    """Raises ManifestError naming every file that does not match; returns the manifest."""
    found = problems(target)
    if found:
        raise ManifestError("; ".join(found))
    return read(manifest_path(target))


def resume(directory: PathLike, results: Iterable[PathLike]) -> List[str]:
    """What a job calls when it starts on a folder a killed run may have left: the dead writers'
    temporary files removed (atomic_io.clean_temps); a listed file that does not match deleted
    and dropped from the manifest (the job makes it again); `results` found on disk but not yet
    listed (written atomically, so complete: the kill came between the file and the manifest)
    recorded. Returns the problems of the dropped files."""
    directory = Path(directory)
    atomic_io.clean_temps(directory)
    mpath = manifest_path(directory)
    if not directory.is_dir():
        return []
    m = read(mpath) if mpath.is_file() else {"format": FORMAT, "files": {}}
    dropped = []
    for name, want in list(m["files"].items()):
        problem = _entry_problem(mpath, name, want)
        if problem:
            dropped.append(problem)
            (directory / name).unlink(missing_ok=True)
            del m["files"][name]
    if dropped:
        atomic_io.write_json(mpath, m, sort_keys=True)
    fresh = [f for f in map(Path, results) if f.is_file() and _name(directory, f) not in m["files"]]
    if fresh or not mpath.is_file():
        record(directory, fresh)
    return dropped


def add_parser(sub) -> None:
    m = sub.add_parser("manifest", help="the manifests long jobs keep of their files").add_subparsers(
        dest="manifest_command", required=True, metavar="MANIFESTCOMMAND")
    c = m.add_parser("check", help="every file a manifest lists: present, its size and SHA-256 (exit 1 naming "
                                   "each that is not)")
    c.add_argument("target", type=Path, nargs="+", metavar="DIR_OR_FILE",
                   help="a job's folder (DIR/manifest.json), its output file (OUT.manifest.json) or a manifest")
    c.set_defaults(func=cmd_check)


def cmd_check(args) -> int:
    bad = 0
    for t in args.target:
        mpath = manifest_path(t)
        found = problems(t)
        for p in found:
            print(f"ttbot: {p}", file=sys.stderr)
        bad += len(found)
        if not found:
            print(f"{mpath}: {len(read(mpath)['files'])} files match")
    return 1 if bad else 0
