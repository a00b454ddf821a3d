"""``ttbot anticipation outcomes``: the outcome of every preparation pose x reaction time.

The anticipation paper (Wang et al., IROS 2011, Sec. IV; ALGORITHMS.md part A, Experiments):
"for each recorded rally in the training set, we simulate the outcome of every combination of the
preparation pose and reaction time". Here every incoming ball of a set (every usable opponent
stroke of its rallies) is flown again from its recorded state just after the opponent's contact
(position, velocity, spin and the flight's drawn coefficients: the stroke rows' ``ball_*``), and the
robot is made to start its move to pose p at reaction time tau; the rest runs as in play
(perception of the ball, prediction, striking, the stroke judge), one fresh loop per episode
(``_core.simulate_episodes``, rt/outcome_episode.h).

Reaction times. The decision steps are the racket frames of the stroke's series, from the first
one at which perception has seen the swing start (the swing detector of
``samples.swing_start_utime``) to ``WINDOW_AFTER_S`` after the contact; every ``step``-th of them
(default 2: 30 Hz, half the racket frame rate, documented coarser step). A decision on frame k is
made at the next racket tick (the tracker hands over a frame one tick after its exposure), so the
move starts ``DECISION_LATENCY_S`` after the frame's exposure; ``tau`` is that start relative to the
contact (the end of the physics step of the opponent's contact, ``stroke_ball_utime``).

Timing. An episode's run starts with the arm at rest in the awaiting pose; the ball enters at
``ball_t`` = the recorded contact time shifted by a whole number of ``PHASE_PERIOD_S`` (a multiple of
every task period: physics 1 ms, control 2 ms, ball cameras 5 ms, racket cameras 1/60 s), so every
task runs at the phase it had in the recording, and just late enough that the move starts at
t >= 0.

Repetitions. Repetition r of a stroke runs with one seed for all of its (pose, tau) episodes
(common random numbers: the comparison between poses and times is not blurred by perception
noise); repetitions differ in the perception noise. The simulated arm has no execution noise
model, so the repetitions do not vary its execution (noted in the README).

Files: ``DIR/<set>/<seed>_<stroke_id>.npz``, one per stroke, written atomically; a run that is
interrupted resumes and computes only the strokes whose file is missing. ``DIR/outcomes.json``
holds the settings; a resume with other settings is refused.

Replay check: with the robot out of the way (``strike.enabled: false``, and the ball flies through
the awaiting racket, which holds the blade just in front of the plane) the replayed ball crosses
the hitting plane where the recording's truth says (``stroke_true_hit``): the distance is stored
per stroke (``replay_error_m``).
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from ttbot import atomic_io, file_manifest
from ttbot import overrides as ov
from ttbot import paths
from ttbot.anticipation import samples as smp
from ttbot.dataset import manifest as mf
from ttbot.dataset import table as tbl
from ttbot.executor import make_executor

logger = logging.getLogger(__name__)

POSES = ("forehand", "middle", "backhand")  # actions 1, 2, 3 (decision_t.ACTION_*)
SETS = ("train", "test", "other_players")
PHASE_PERIOD_S = 0.05  # 1/20 s: a whole number of periods of every task (1 ms, 2 ms, 5 ms, 1/60 s)
RACKET_PERIOD_S = 1.0 / 60.0
DECISION_LATENCY_S = RACKET_PERIOD_S  # a frame's estimate is collected one racket tick after its exposure
WINDOW_AFTER_S = 0.3  # the decision window goes on this long after the contact
LEAD_S = 0.01  # the earliest move starts at least this long after the run's start
JUDGE_S = 2.5  # an episode runs at most this long after its ball enters (the slowest recorded flight to the plane takes 1.8 s)
FORMAT = 1


@dataclass(frozen=True)
class Settings:
    reps: int = 5
    step: int = 2  # every step-th racket frame of the window
    seed: int = 1
    ball_source: str = "projected"  # the ball cameras' perception (fast vision mode, or "images")

    def check(self) -> None:
        if self.reps < 1:
            raise ValueError("reps must be >= 1")
        if self.step < 1:
            raise ValueError("step must be >= 1")
        if self.ball_source not in ("projected", "images"):
            raise ValueError(f"ball_source {self.ball_source!r}: projected or images")


def decision_frames(table: tbl.Table, i: int, since: np.ndarray, step: int) -> np.ndarray:
    """Sample rows (into the table's sample group) of stroke i's decision steps: every step-th
    racket frame from the first with a perceived swing start to WINDOW_AFTER_S after the contact."""
    lo = int(table["stroke_series_start"][i])
    n = int(table["stroke_series_len"][i])
    rows = np.arange(lo, lo + n)
    end = int(table["stroke_ball_utime"][i]) + int(round(WINDOW_AFTER_S * 1e6))
    ok = np.isfinite(since[rows]) & (table["sample_utime"][rows] <= end)
    rows = rows[ok]
    return rows[::step]


def _ball_t_us(contact_us: int, lead_us: int) -> int:
    """The run time at which the recorded ball enters: the contact shifted by whole phase periods,
    at least `lead_us` after the start."""
    period = int(round(PHASE_PERIOD_S * 1e6))
    return contact_us - ((contact_us - lead_us) // period) * period


def stroke_jobs(table: tbl.Table, set_name: str, settings: Settings, config: str, out: Path) -> List[dict]:
    """One job per stroke of the set whose outcome file is still missing."""
    since = smp.swing_since(table)
    jobs = []
    for i in range(tbl.n_rows(table, "stroke")):
        key = f"{int(table['stroke_seed'][i])}_{int(table['stroke_stroke_id'][i])}"
        path = out / set_name / f"{key}.npz"
        if path.is_file():
            continue
        rows = decision_frames(table, i, since, settings.step)
        contact = int(table["stroke_ball_utime"][i])
        tau_us = table["sample_utime"][rows].astype(np.int64) + int(round(DECISION_LATENCY_S * 1e6)) - contact
        jobs.append({
            "path": str(path), "config": config, "settings": asdict(settings), "set": set_name,
            "stroke_seed": int(table["stroke_seed"][i]), "stroke_id": int(table["stroke_stroke_id"][i]),
            "rally_id": int(table["stroke_rally_id"][i]), "frame_utime": table["sample_utime"][rows].tolist(),
            "tau_us": tau_us.tolist(), "contact_us": contact,
            "pos": table["stroke_ball_pos"][i].tolist(), "vel": table["stroke_ball_vel"][i].tolist(),
            "spin": table["stroke_ball_spin"][i].tolist(), "coefficients": table["stroke_ball_coefficients"][i].tolist(),
            "true_hit": table["stroke_true_hit"][i].tolist(),
        })
    return jobs


def rep_seed(settings_seed: int, stroke_seed: int, stroke_id: int, rep: int) -> int:
    """The executive seed of repetition `rep` of a stroke (disjoint from the recordings' seeds)."""
    h = hashlib.sha256(f"outcomes:{settings_seed}:{stroke_seed}:{stroke_id}:{rep}".encode()).digest()
    return int.from_bytes(h[:6], "little")


def overrides(settings: Settings, strike: bool = True) -> dict:
    """Config overrides of the episodes: fast clock, in-process wire, the launcher's world without
    its serves (the episode brings the ball), the opponent's racket left out of perception (a
    forced move needs no decision)."""
    o = ov.merge({"executive": {"clock": "fast", "duration_s": 0.0, "lock_memory": False},
                  "world": {"opponent": {"enabled": False}},
                  "perception": {"ball_source": settings.ball_source, "racket": {"source": "truth_plus_noise"}}},
                 ov.in_process_wire())
    if not strike:
        o["strike"] = {"enabled": False}
    return o


def _config_text(settings: Settings, ball_t_us: int, strike: bool = True) -> str:
    """The episodes' overrides as text, running at most JUDGE_S after the ball enters."""
    return ov.dump(ov.merge(overrides(settings, strike),
                            {"executive": {"duration_s": (ball_t_us + int(round(JUDGE_S * 1e6))) * 1e-6}}))


def _episode(job: dict, ball_t_us: int, seed: int, pose: Optional[str], move_us: int, solid: bool = True) -> dict:
    return {"ball_t": ball_t_us * 1e-6, "pos": job["pos"], "vel": job["vel"], "spin": job["spin"],
            "coefficients": job["coefficients"], "pose": pose, "move_t": move_us * 1e-6, "seed": seed,
            "robot_racket_solid": solid}


def replay_check(job: dict, ball_t_us: int, seed: int, settings: Settings) -> dict:
    """The replay check's episode: the robot out of the way (strike off, the ball flying through
    its racket), run until the ball crosses the hitting plane (``crossed``, ``cross_t``,
    ``cross_pos``)."""
    from ttbot import _core

    return _core.simulate_episodes(job["config"], _config_text(settings, ball_t_us, strike=False),
                                   [_episode(job, ball_t_us, seed, None, 0, solid=False)])[0]


def move_ball_t_us(contact_us: int, tau_us: int) -> int:
    """The run time at which the ball enters in the episodes of a move at tau: just early enough
    for the move (a later move needs no idle arm before it: ~0.4 s less to simulate for the late
    ones)."""
    return _ball_t_us(contact_us, int(round(LEAD_S * 1e6)) + max(0, -int(tau_us)))


def simulate_move(job: dict, k: int, pose: str, seed: int) -> dict:
    """One episode of a stroke job, as run_stroke runs it: the move to `pose` at the job's k-th
    reaction time, executive seed `seed` (the Gymnasium env's live mode, ttbot.gym)."""
    from ttbot import _core

    tau = int(job["tau_us"][k])
    bt = move_ball_t_us(int(job["contact_us"]), tau)
    s = Settings(**job["settings"])
    return _core.simulate_episodes(job["config"], _config_text(s, bt), [_episode(job, bt, seed, pose, bt + tau)])[0]


def run_stroke(job: dict) -> dict:
    """Simulates every (tau, pose, rep) episode of one stroke and writes its file."""
    from ttbot import _core

    s = Settings(**job["settings"])
    tau = np.asarray(job["tau_us"], dtype=np.int64)
    contact = int(job["contact_us"])
    seeds = [rep_seed(s.seed, job["stroke_seed"], job["stroke_id"], r) for r in range(s.reps)]
    ball_ts = [move_ball_t_us(contact, t) for t in tau]

    check = replay_check(job, _ball_t_us(contact, int(round(LEAD_S * 1e6))), seeds[0], s)
    replay_error = float(np.linalg.norm(np.asarray(check["cross_pos"]) - np.asarray(job["true_hit"]))) \
        if check["crossed"] else float("inf")

    episodes = [_episode(job, bt, seeds[r], pose, bt + int(t))
                for t, bt in zip(tau, ball_ts) for pose in POSES for r in range(s.reps)]
    results = _core.simulate_episodes(job["config"], _config_text(s, max(ball_ts)), episodes) if episodes else []
    shape = (len(tau), len(POSES), s.reps)

    def field(name, dtype):
        return np.asarray([r[name] for r in results], dtype=dtype).reshape(shape)

    arrays = {
        "tau_s": tau * 1e-6, "frame_utime": np.asarray(job["frame_utime"], dtype=np.int64),
        "returned": field("returned", bool), "hit": field("hit", bool), "judged": field("judged", bool),
        "refused": field("refused", bool), "reward": field("reward", float),
        "min_distance": field("min_distance", float), "max_torque_ratio": field("max_torque_ratio", float),
        "seeds": np.asarray(seeds, dtype=np.int64), "replay_error_m": np.float64(replay_error),
        "stroke_seed": np.int64(job["stroke_seed"]), "stroke_id": np.int64(job["stroke_id"]),
        "rally_id": np.int64(job["rally_id"]),
    }
    # The data sets' writer (fixed zip timestamps): the same outcomes give the same bytes.
    tbl.write_atomic(job["path"], tbl.to_bytes(arrays))
    return {"path": job["path"], "replay_error_m": replay_error, "episodes": len(episodes),
            "returned": int(arrays["returned"].sum())}


def _check_settings(out: Path, settings: Settings, data_manifest: dict) -> None:
    meta = {"format": FORMAT, "settings": asdict(settings), "data_seed": data_manifest.get("seed"),
            "data_files": data_manifest.get("files", {})}
    f = out / "outcomes.json"
    if f.is_file():
        old = json.loads(f.read_text())
        if old != meta:
            raise ValueError(f"{out} holds outcomes of other settings or data ({f}); use another --out")
        return
    out.mkdir(parents=True, exist_ok=True)
    tbl.write_json(f, meta)


def _resume_manifest(out: Path) -> None:
    """Before simulating: what a killed run left behind tidied (file_manifest.resume); a stroke
    file that does not match its manifest entry is removed, so it is simulated again."""
    for problem in file_manifest.resume(out, sorted(out.glob("*/*.npz")) + [out / "outcomes.json"]):
        logger.warning("%s: simulated again", problem)


def compute(data: Path, out: Path, settings: Settings = Settings(), sets: Sequence[str] = SETS,
            workers: Optional[int] = None, scheduler: Optional[str] = None,
            limit: Optional[int] = None) -> List[dict]:
    """Outcome files of every stroke of `sets` (missing ones only); `limit` strokes per set at
    most (the --quick setting). Returns the jobs' summaries of this run."""
    from ttbot.anticipation import cross_validation as cv

    data = Path(data)
    tables = cv.load_sets(data, list(sets))
    return compute_tables(tables, out, settings, mf.read(data), workers, scheduler, limit)


def compute_tables(tables: Dict[str, tbl.Table], out: Path, settings: Settings = Settings(),
                   data_manifest: Optional[dict] = None, workers: Optional[int] = None,
                   scheduler: Optional[str] = None, limit: Optional[int] = None) -> List[dict]:
    """compute() on tables in memory; `data_manifest` (their data set's) keys the settings file."""
    settings.check()
    out = Path(out)
    _check_settings(out, settings, data_manifest or {})
    _resume_manifest(out)
    config = str(paths.find_default_config())
    jobs = []
    for name, table in tables.items():
        (out / name).mkdir(parents=True, exist_ok=True)
        if limit is not None:
            table = tbl.select(table, np.arange(min(limit, tbl.n_rows(table, "stroke"))), np.arange(0))
        jobs += stroke_jobs(table, name, settings, config, out)
    logger.info("%d strokes to simulate", len(jobs))
    with make_executor(workers, scheduler) as ex:
        return ex.map(run_stroke, jobs, desc="strokes", on_result=lambda r: file_manifest.record(out, [r["path"]]))


@dataclass
class StrokeOutcomes:
    """One stroke's outcome table (the file's arrays)."""

    tau_s: np.ndarray  # (T,) move start relative to the contact [s]
    frame_utime: np.ndarray  # (T,) the racket frame each decision is made on [us]
    returned: np.ndarray  # (T, 3, R) bool
    replay_error_m: float
    stroke_seed: int
    stroke_id: int
    rally_id: int

    @property
    def outcomes(self) -> np.ndarray:
        """(T, 3, R) int8: +1 returned, -1 not (the MDP's terminal rewards)."""
        return np.where(self.returned, 1, -1).astype(np.int8)


def load_stroke(path: Path) -> StrokeOutcomes:
    with np.load(path) as z:
        return StrokeOutcomes(tau_s=z["tau_s"], frame_utime=z["frame_utime"], returned=z["returned"],
                              # scalars: stored as one-element arrays (tbl.to_bytes writes ndim >= 1)
                              replay_error_m=float(z["replay_error_m"].item()), stroke_seed=int(z["stroke_seed"].item()),
                              stroke_id=int(z["stroke_id"].item()), rally_id=int(z["rally_id"].item()))


def load_set(out: Path, set_name: str, table: tbl.Table) -> List[StrokeOutcomes]:
    """Every stroke's outcomes of a set, in the table's stroke order; names the missing files."""
    out = Path(out)
    files = [out / set_name / f"{int(s)}_{int(k)}.npz" for s, k in zip(table["stroke_seed"], table["stroke_stroke_id"])]
    missing = [str(f) for f in files if not f.is_file()]
    if missing:
        raise FileNotFoundError(f"{len(missing)} outcome files of set {set_name!r} are missing "
                                f"(run `ttbot anticipation outcomes` again to finish them): {', '.join(missing[:5])}"
                                + (" ..." if len(missing) > 5 else ""))
    return [load_stroke(f) for f in files]
