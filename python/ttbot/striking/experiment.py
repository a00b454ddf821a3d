"""``ttbot striking learn``: the striking-point paper's experiment (Sec. III-B.2; ALGORITHMS.md
part B) and the issue's comparisons beyond it.

Each run: an empty database (U_N, Sigma_h, gamma as given), `trials` launcher serves to the
region against its pose, ttbot-rt with the learned selector and the learner (learner.py) in a
private network namespace (learning.py; udpm, the project's network rule), on the fast clock with
``executive.serve_hold`` (each serve waits until the database updated from the stroke before it
has been pushed and answered, so the run is deterministic given its seed). Then, on ttbot-rt
alone (memq, in process):

- ``vhp``: the virtual-plane selector on the run's own serves (same seed: the launcher's draws
  do not depend on the robot), its mean reward the paper's baseline of Fig. 2;
- ``frozen``: the learned database, frozen (``strike.striking_model``), on `frozen_serves` new
  serves, and the virtual plane on the same serves: return rates with Wilson intervals.

Runs are independent and go through the project's executor (process pool, or Dask with a
scheduler). A killed run resumes with the results of an uninterrupted one (learning.py: a
deterministic replay, each segment held against ttbot-rt's log).

The results (``striking.json``) hold nothing that depends on the wall clock or on how often the
run was started; those figures (update and answer times, learning wall time, segments, the
learner's push counts) go beside it to ``striking.timings.json`` (:func:`timings`).

Fig. 2: the mean of every `block` (6) consecutive rewards, 20 points per run, mean and standard
deviation over the runs; the return rate per block beside it.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import List, Optional, Tuple

import numpy as np

from ttbot.anticipation.in_play import returned
from ttbot.striking import learner as lrn
from ttbot.striking.database import DEFAULT_CAPACITY, DEFAULT_GAMMA, DEFAULT_SIGMA_H_INV2
from ttbot.striking.learning import learn

REGION_POSE = {"forehand": "forehand", "middle": "middle", "backhand": "backhand", "spread": "oracle"}


@dataclass
class LearnSettings:
    runs: int = 3
    trials: int = 120
    region: str = "forehand"
    capacity: int = DEFAULT_CAPACITY
    gamma: float = DEFAULT_GAMMA
    sigma_h_inv2: tuple = DEFAULT_SIGMA_H_INV2
    seed: int = 1
    block: int = 6
    frozen_serves: int = 100
    launcher: dict = field(default_factory=dict)  # extra world.launcher overrides (the harder settings)
    react_at: Optional[float] = None  # strike.react_after_s (a late reaction)

    def run_seed(self, r: int) -> int:
        return 1000 * self.seed + r


def run_overrides(s: LearnSettings, serves: int, seed: int, selector: str, striking_model: Optional[Path] = None,
                  url: Optional[str] = None) -> dict:
    from ttbot import evaluate
    from ttbot import overrides as ov

    o = evaluate.overrides(s.region, REGION_POSE[s.region], serves, seed, s.react_at)
    strike = {"selector": selector, "striking": {"capacity": s.capacity, "gamma": s.gamma,
                                                 "sigma_h_inv2": list(s.sigma_h_inv2)}}
    if striking_model is not None:
        strike["striking_model"] = str(striking_model)
    o = ov.merge(o, {"strike": strike, "world": {"launcher": dict(s.launcher)}})
    if url is not None:
        o = ov.merge(o, {"lcm": {"url": url}, "executive": {"serve_hold": True}})
    return o


def play(s: LearnSettings, serves: int, seed: int, selector: str, log: Path, striking_model: Optional[Path] = None):
    """ttbot-rt alone, in process (memq): the stroke results of `serves` serves."""
    from ttbot import _core, paths
    from ttbot import overrides as ov

    from ttbot.anticipation.in_play import stroke_results

    _core.run_system(str(paths.default_config()), ov.dump(run_overrides(s, serves, seed, selector, striking_model)),
                     str(log))
    return stroke_results(log)[:serves]


def one_run(job) -> dict:
    """Learning, the virtual plane on the same serves, and the frozen comparison of run r; its
    wall-clock figures under "timings" (module doc)."""
    from ttbot.anticipation.cross_validation import wilson95

    s, r, out = job
    out = Path(out)
    t0 = time.monotonic()
    segments = learn(s, r, out)["segments"]
    learn_s = time.monotonic() - t0
    state = lrn.LearnerState.open(out / "state", None)
    # The last learner's summary: it handled every trial (replayed or learned). A run whose learning
    # ended in an earlier start that was killed before the summary was written has none.
    summary = json.loads((out / "learner.json").read_text()) if (out / "learner.json").is_file() else {}
    trials = state.trials[:s.trials]
    vhp = play(s, s.trials, s.run_seed(r), "virtual_plane", out / "vhp.lcmlog")
    new_seed = s.run_seed(r) + 500_000
    frozen_l = play(s, s.frozen_serves, new_seed, "learned", out / "frozen_learned.lcmlog",
                    striking_model=out / "state" / lrn.DATABASE_FILE)
    frozen_v = play(s, s.frozen_serves, new_seed, "virtual_plane", out / "frozen_vhp.lcmlog")

    def rate(results):
        k = sum(returned(x) for x in results)
        return {"returned": k, "n": len(results), "rate": k / max(len(results), 1), "ci95": wilson95(k, len(results))}

    return {
        "run": r, "seed": s.run_seed(r),
        "rewards": [t.reward for t in trials], "returned": [t.returned for t in trials],
        "truth_rewards": [t.truth_reward for t in trials], "joined": [t.joined for t in trials],
        "updates": [t.update for t in trials], "database_size": state.database.N,
        "vhp_rewards": [float(x.reward) for x in vhp], "vhp_returned": [returned(x) for x in vhp],
        "frozen": {"learned": rate(frozen_l), "virtual_plane": rate(frozen_v),
                   "learned_rewards": [float(x.reward) for x in frozen_l],
                   "learned_returned": [returned(x) for x in frozen_l],
                   "vhp_rewards": [float(x.reward) for x in frozen_v]},
        "timings": {"learn_wall_s": learn_s, "segments": len(segments), "learner": summary,
                    "update_ms": summary.get("update_ms", [])[:s.trials],
                    "answer_ms": summary.get("answer_ms", [])[:s.trials]},
    }


def blocks(values: List[float], size: int) -> List[float]:
    v = np.asarray(values, float)
    n = len(v) // size
    return v[:n * size].reshape(n, size).mean(1).tolist()


def auc(scores, labels) -> float:
    """Area under the ROC curve of `scores` for `labels` (Mann-Whitney, ties counted half)."""
    s, y = np.asarray(scores, float), np.asarray(labels, bool)
    pos, neg = s[y], s[~y]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    greater = (pos[:, None] > neg[None, :]).sum() + 0.5 * (pos[:, None] == neg[None, :]).sum()
    return float(greater / (len(pos) * len(neg)))


def summarise(s: LearnSettings, runs: List[dict]) -> dict:
    from ttbot.anticipation.cross_validation import wilson95
    from ttbot.anticipation.in_play import newcombe

    B = np.array([blocks(x["rewards"], s.block) for x in runs])
    Rb = np.array([blocks([float(v) for v in x["returned"]], s.block) for x in runs])
    q = max(1, s.trials // 4)
    first = [float(np.mean(x["rewards"][:q])) for x in runs]
    last = [float(np.mean(x["rewards"][-q:])) for x in runs]
    vhp = [float(np.mean(x["vhp_rewards"])) for x in runs]
    kl = sum(x["frozen"]["learned"]["returned"] for x in runs)
    kv = sum(x["frozen"]["virtual_plane"]["returned"] for x in runs)
    n = sum(x["frozen"]["learned"]["n"] for x in runs)
    nv = sum(x["frozen"]["virtual_plane"]["n"] for x in runs)
    all_r = [v for x in runs for v in x["rewards"] + x["frozen"]["learned_rewards"]]
    all_y = [v for x in runs for v in x["returned"] + x["frozen"]["learned_returned"]]
    own = np.array([v for x in runs for v in x["rewards"]])
    truth = np.array([v for x in runs for v in x["truth_rewards"]])
    return {
        "settings": asdict(s),
        "runs": [{"rewards": x["rewards"], "returned": x["returned"]} for x in runs],
        "block_mean": B.mean(0).tolist(), "block_std": B.std(0).tolist(),
        "block_return_mean": Rb.mean(0).tolist(), "block_return_std": Rb.std(0).tolist(),
        "first_quarter_mean": first, "last_quarter_mean": last,
        "rises_every_run": all(l > f for f, l in zip(first, last)),
        "vhp_mean_reward": float(np.mean(vhp)), "vhp_mean_reward_per_run": vhp,
        "last_above_vhp_every_run": all(l > v for l, v in zip(last, vhp)),
        "learning_return_rate": float(np.mean([v for x in runs for v in x["returned"]])),
        "vhp_learning_serves_return_rate": float(np.mean([v for x in runs for v in x["vhp_returned"]])),
        "frozen": {"learned": {"returned": kl, "n": n, "rate": kl / max(n, 1), "ci95": wilson95(kl, n)},
                   "virtual_plane": {"returned": kv, "n": nv, "rate": kv / max(nv, 1), "ci95": wilson95(kv, nv)},
                   "difference_points": 100 * (kl / max(n, 1) - kv / max(nv, 1)),
                   "difference_ci95_points": [100 * d for d in newcombe(kl, n, kv, nv)],
                   "per_run": [x["frozen"]["learned"] | {"vhp": x["frozen"]["virtual_plane"]} for x in runs]},
        "reward_auc": auc(all_r, all_y), "reward_auc_n": [int(np.sum(all_y)), int(len(all_y) - np.sum(all_y))],
        "own_vs_truth_reward": {"mean_abs_difference": float(np.mean(np.abs(own - truth))),
                                "correlation": float(np.corrcoef(own, truth)[0, 1]) if own.std() > 0 else float("nan")},
        "database_size": [x["database_size"] for x in runs],
        "unjoined": [sum(not j for j in x["joined"]) for x in runs],
    }


def timings(runs: List[dict]) -> dict:
    """The runs' wall-clock figures (kept out of the results, module doc): the update and the
    answer to each push [ms], learning's wall time, segments played by the last start, and each
    run's last learner summary (push counts)."""
    t = [x["timings"] for x in runs]
    answers = [a for x in t for a in x["answer_ms"] if a is not None]
    updates = [u for x in t for u in x["update_ms"]]
    return {
        "update_ms_max": max(updates) if updates else float("nan"),
        "answer_ms_median": float(np.median(answers)) if answers else float("nan"),
        "answer_ms_max": float(np.max(answers)) if answers else float("nan"),
        "learn_wall_s": [x["learn_wall_s"] for x in t],
        "segments": [x["segments"] for x in t],
        "runs": t,
    }


def experiment(s: LearnSettings, out: Path, workers: Optional[int] = None,
               scheduler: Optional[str] = None) -> Tuple[dict, dict]:
    """(the results, their wall-clock figures) of `s.runs` runs (module doc)."""
    from ttbot.executor import make_executor

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(s, r, str(out / f"run{r}")) for r in range(s.runs)]
    with make_executor(workers, scheduler) as ex:
        runs = ex.map(one_run, jobs, desc="striking runs")
    return summarise(s, runs), timings(runs)


def plot(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = result["settings"]
    x = np.arange(1, len(result["block_mean"]) + 1) * s["block"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.errorbar(x, result["block_mean"], yerr=result["block_std"], fmt="o-", capsize=3, label="learned (mean ± sd, runs)")
    a.axhline(result["vhp_mean_reward"], color="grey", ls="--", label="virtual plane, same serves")
    a.set_xlabel("trial")
    a.set_ylabel(f"mean reward of {s['block']} trials")
    launcher = ", ".join(f"{k} {v}" for k, v in (s.get("launcher") or {}).items())
    a.set_title(f"Fig. 2: {s['runs']} runs, {s['region']}{', ' + launcher if launcher else ''}, "
                f"U_N {s['capacity']}, γ {s['gamma']}", fontsize=9)
    a.legend(loc="lower right", fontsize=8)
    b.errorbar(x, 100 * np.array(result["block_return_mean"]), yerr=100 * np.array(result["block_return_std"]),
               fmt="s-", capsize=3, color="tab:green", label="learning, per block")
    f = result["frozen"]
    for key, colour in (("learned", "tab:blue"), ("virtual_plane", "grey")):
        lo, hi = f[key]["ci95"]
        b.axhspan(100 * lo, 100 * hi, color=colour, alpha=0.15, label=f"frozen {key.replace('_', ' ')} (95 % CI)")
    b.set_xlabel("trial")
    b.set_ylabel("returned [%]")
    b.set_ylim(0, 105)
    b.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    from ttbot.plots import save

    save(fig, path, dpi=120)
    plt.close(fig)
