"""``ttbot dataset build``: records and extracts every set, set by set, into one directory.

    DIR/knowledge_base.npz  train.npz  test.npz  other_players.npz   (ttbot.dataset.table)
    DIR/manifest.json                                                 (ttbot.dataset.manifest)
    DIR/logs/<set>/*.lcmlog   the recordings: deleted once extracted, unless keep_logs; a log
                              that fails to read stays for a look

Each set's file is written atomically and the manifest is rewritten after each set, so a build
that fails (a truncated log: ``file: byte offset N: reason``) keeps the sets before it. Running
the build again into the same directory keeps every set whose manifest entry and file still
match (same seed, config and plan; checksum verified) and builds the rest.
"""

from __future__ import annotations

import logging
import shutil
import time
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

from ttbot import atomic_io, logs, paths
from ttbot.dataset import manifest as mf
from ttbot.dataset import record, sets
from ttbot.dataset import table as tbl
from ttbot.executor import make_executor

logger = logging.getLogger(__name__)


def _plan_entry(spec: sets.SetSpec, seed: int) -> dict:
    return {"unit": spec.unit, "count": spec.count, "file": f"{spec.name}.npz",
            "parts": [{"player": p.player, "count": p.count, "first_seed": sets.job_seed(seed, p, 0),
                       "job_duration_s": spec.job_duration_s} for p in spec.parts]}


def _seeds_used(t: tbl.Table, first_seed: int) -> List[int]:
    """The job seeds a part's units came from: every job up to the last one it took from (the
    jobs after it ran but were cut)."""
    used = np.concatenate([t["stroke_seed"], t["rally_seed"]])
    return list(range(first_seed, int(used.max()) + 1)) if len(used) else []


def _start_manifest(out: Path, seed: int, config_yaml: str) -> dict:
    """The existing manifest when it is of the same seed and config, else a new one."""
    fresh = mf.new(seed, config_yaml)
    if not mf.path(out).is_file():
        return fresh
    old = mf.read(out)
    if old["seed"] != seed or old["config_hash"] != fresh["config_hash"]:
        raise record.DatasetError(
            f"{out} holds a data set of seed {old['seed']} and config {old['config_hash'][:12]}; "
            f"this build is seed {seed}, config {fresh['config_hash'][:12]}: use another --out")
    # Sets kept from an earlier build keep their own code_version; the manifest's top level names
    # the code of this build (a mix is visible per set).
    old["code_version"] = fresh["code_version"]
    return old


def _set_is_intact(manifest: dict, out: Path, name: str) -> bool:
    fname = f"{name}.npz"
    digest = manifest["files"].get(fname)
    return digest is not None and (out / fname).is_file() and mf.sha256_file(out / fname) == digest


def _drop_set(manifest: dict, name: str) -> None:
    manifest["sets"].pop(name, None)
    manifest.get("seeds", {}).pop(name, None)
    manifest["counts"].pop(name, None)
    for f in [f for f in manifest["files"] if f == f"{name}.npz" or f.startswith(f"logs/{name}/")]:
        del manifest["files"][f]


def _record_set(out: Path, spec: sets.SetSpec, entry: dict, manifest: dict, seed: int, recorder, ex,
                n_workers: int, keep_logs: bool) -> None:
    """Records, extracts and saves one set; enters it in `manifest` and writes the manifest."""
    t_set = time.monotonic()
    log_dir = out / "logs" / spec.name
    parts = [(part, record.record_part(recorder, spec, part, seed, ex, n_workers, log_dir, keep_logs))
             for part in spec.parts]
    table = tbl.concat([t for _, t in parts])
    tbl.save(table, out / entry["file"])
    for (part, t), p in zip(parts, entry["parts"]):
        p["strokes"], p["rallies"] = tbl.n_rows(t, "stroke"), tbl.n_rows(t, "rally")
        p["seeds"] = _seeds_used(t, p["first_seed"])
    manifest.setdefault("seeds", {})[spec.name] = [s for p in entry["parts"] for s in p["seeds"]]
    entry.update(strokes=tbl.n_rows(table, "stroke"), rallies=tbl.n_rows(table, "rally"),
                 samples=tbl.n_rows(table, "sample"), code_version=mf.code_version())
    manifest["sets"][spec.name] = entry
    manifest["counts"][spec.name] = spec.count
    mf.add_file(manifest, out, entry["file"])
    if keep_logs:
        for f in sorted(log_dir.glob("*.lcmlog")):
            mf.add_file(manifest, out, f.relative_to(out).as_posix())
    elif log_dir.is_dir():
        shutil.rmtree(log_dir)
    mf.write(out, manifest)
    logger.info("%s: %d %s (%d strokes, %d rallies) in %.1f s", spec.name, spec.count, spec.unit,
                entry["strokes"], entry["rallies"], time.monotonic() - t_set)


def build(out, seed: int = 1, workers: Optional[int] = None, scheduler: Optional[str] = None,
          recorder=None, specs: Optional[Sequence[sets.SetSpec]] = None, keep_logs: bool = False) -> dict:
    """Builds the sets of `specs` (default :func:`ttbot.dataset.sets.default_sets`) into `out`;
    returns the manifest. The first error stops the build; the sets done before it stay.
    Progress goes to the log (INFO), and to a bar per round of jobs (ttbot.progress)."""
    out = Path(out)
    if recorder is None:
        cfg = paths.find_default_config()
        recorder = record.SimRecorder(str(cfg) if cfg else "")
    specs = list(specs) if specs is not None else sets.default_sets()
    config_yaml = recorder.config_text()  # fails here, before any job, on a config without opponent
    out.mkdir(parents=True, exist_ok=True)
    atomic_io.clean_temps(out)  # a killed build's
    manifest = _start_manifest(out, seed, config_yaml)
    n_workers = record.default_workers(workers)
    t_build = time.monotonic()
    done: List[str] = []
    current = None
    try:
        with make_executor(n_workers, scheduler) as ex:
            for spec in specs:
                entry = _plan_entry(spec, seed)
                if mf.set_entry_matches(manifest, spec.name, entry, seed, manifest["config_hash"]) \
                        and _set_is_intact(manifest, out, spec.name):
                    logger.info("%s: kept (%d %s, checksum ok)", spec.name, manifest["counts"][spec.name], spec.unit)
                    done.append(spec.name)
                    continue
                _drop_set(manifest, spec.name)
                current = spec.name
                _record_set(out, spec, entry, manifest, seed, recorder, ex, n_workers, keep_logs)
                current = None
                done.append(spec.name)
    except logs.LogCorruptError:
        mf.write(out, manifest)  # the bad log stays under logs/, for a look
        logger.warning("%s: failed; sets kept: %s", current, ", ".join(done) or "none")
        raise
    except KeyboardInterrupt:
        # Handled outside the executor's block, so its workers have ended. The set under way
        # leaves nothing: its logs (the last ones cut short) go, and so does its file if it was
        # saved before the manifest that would list it.
        if current is not None:
            shutil.rmtree(out / "logs" / current, ignore_errors=True)
            (out / f"{current}.npz").unlink(missing_ok=True)
        mf.write(out, manifest)
        logger.warning("interrupted during %s; sets kept: %s", current, ", ".join(done) or "none")
        raise
    finally:
        logs_root = out / "logs"
        if logs_root.is_dir() and not any(logs_root.iterdir()):
            logs_root.rmdir()
    logger.info("built %s in %.1f s -> %s", ", ".join(done), time.monotonic() - t_build, out)
    return manifest
