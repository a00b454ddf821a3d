"""DIR/manifest.json: what a data set directory holds and how it was made.

    {
      "format": 1,
      "code_version": "0.1.0+<git describe>",
      "config_hash": "<sha256 of the merged config YAML every job shares>",
      "seed": S,                        # the build seed
      "counts": {"knowledge_base": 600, "train": 220, ...},   # complete sets only
      "seeds": {name: [job seeds the set's units came from]},
      "sets": {name: {"unit", "count", "strokes", "rallies", "samples", "file", "code_version",
                      "parts": [{"player", "count", "first_seed", "seeds", "job_duration_s",
                                 "strokes", "rallies"}]}},
      "files": {"knowledge_base.npz": "<sha256>", ...}        # every file but the manifest
    }

A set is listed only once its file is complete, and the manifest is rewritten (atomically)
after every set, so a build that stops keeps what it finished. :func:`verify` recomputes every
checksum and raises :class:`ManifestError` naming the first file that differs or is missing.
The manifest holds no times or host names: the same seed and code give the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path
from typing import Dict, List, Union

import ttbot
from ttbot import file_manifest
from ttbot.dataset import table as tbl

PathLike = Union[str, Path]
NAME = "manifest.json"
FORMAT = 1


class ManifestError(ValueError):
    """A data set directory that does not match its manifest."""


sha256_file = file_manifest.sha256_file  # one checksum for every manifest


def config_hash(config_yaml: str) -> str:
    return hashlib.sha256(config_yaml.encode()).hexdigest()


def code_version() -> str:
    """``ttbot.__version__``, plus ``+<git describe --always --dirty>`` inside a git checkout."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return ttbot.__version__
    describe = out.stdout.strip()
    return f"{ttbot.__version__}+{describe}" if out.returncode == 0 and describe else ttbot.__version__


def new(seed: int, config_yaml: str) -> dict:
    return {"format": FORMAT, "code_version": code_version(), "config_hash": config_hash(config_yaml),
            "seed": seed, "counts": {}, "seeds": {}, "sets": {}, "files": {}}


def path(directory: PathLike) -> Path:
    return Path(directory) / NAME


def read(directory: PathLike) -> dict:
    p = path(directory)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no manifest (not a data set directory, or no set finished)")
    try:
        m = json.loads(p.read_text())
    except json.JSONDecodeError as e:
        raise ManifestError(f"{p}: not valid JSON: {e}") from None
    if m.get("format") != FORMAT:
        raise ManifestError(f"{p}: format {m.get('format')!r}, this code reads {FORMAT}")
    return m


def write(directory: PathLike, manifest: dict) -> None:
    text = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
    tbl.write_atomic(path(directory), text.encode())


def add_file(manifest: dict, directory: PathLike, name: str) -> None:
    manifest["files"][name] = sha256_file(Path(directory) / name)
    manifest["files"] = dict(sorted(manifest["files"].items()))


def verify(directory: PathLike) -> dict:
    """Checks every listed file against its sha256; returns the manifest.

    Raises ManifestError naming the changed or missing file (the first in name order).
    """
    m = read(directory)
    problems: List[str] = []
    for name, digest in m["files"].items():
        f = Path(directory) / name
        if not f.is_file():
            problems.append(f"{f}: missing (listed in the manifest)")
            continue
        actual = sha256_file(f)
        if actual != digest:
            problems.append(f"{f}: changed: sha256 {actual}, manifest says {digest}")
    if problems:
        more = f" (and {len(problems) - 1} more: {'; '.join(problems[1:])})" if len(problems) > 1 else ""
        raise ManifestError(problems[0] + more)
    return m


def set_entry_matches(manifest: dict, name: str, entry: dict, seed: int, cfg_hash: str) -> bool:
    """Whether the manifest already holds set `name` exactly as `entry` would describe it."""
    old = manifest.get("sets", {}).get(name)
    if old is None or manifest.get("seed") != seed or manifest.get("config_hash") != cfg_hash:
        return False
    keys = ("unit", "count")
    return all(old.get(k) == entry.get(k) for k in keys) and \
        [{k: p[k] for k in ("player", "count", "first_seed", "job_duration_s")} for p in old["parts"]] == \
        [{k: p[k] for k in ("player", "count", "first_seed", "job_duration_s")} for p in entry["parts"]]


def counts(manifest: dict) -> Dict[str, int]:
    return dict(manifest.get("counts", {}))
