"""The reaction policy's learning speed on a training set of the paper's order of size (run it
with ``python -m ttbot.anticipation.lspi_bench``; not a timed test, the machine is shared):

- LSPI (Algorithm 1, lspi.py) to convergence on 500 episodes x 40 steps x (1 + 3 x 5) samples
  = 320k samples, for K = 50, 100, 200: goal well under 60 s each;
- one Online LSTD-Q update + solve (Algorithm 2, online_lstdq.py) at K = 200 (dim phi = 802):
  goal <= 5 ms; and the kept inverse against a direct solve afterwards. Timed with the default
  BLAS threads and with one (threadpoolctl): on a 2-core machine that also runs
  simulations, OpenBLAS's threads make an 800 x 800 matrix-vector product ~100x slower than one
  thread does, so one BLAS thread (OPENBLAS_NUM_THREADS=1) is the setting for online updates.

The episodes are synthetic (:func:`synthetic_episodes`), so the bench needs no simulation; only
their sizes matter for the time.
"""

from __future__ import annotations

import time

import numpy as np

from ttbot.anticipation import episodes as eps
from ttbot.anticipation import lspi, online_lstdq
from ttbot.anticipation.rbf_basis import RbfBasis, centre_spacing

LSPI_GOAL_S = 60.0
ONLINE_GOAL_MS = 5.0


def synthetic_episodes(n_episodes: int = 500, T: int = 40, R: int = 5, seed: int = 0):
    """Episodes of a toy anticipation problem: the true hitting point y ~ U(-0.6, 0.6) m, a
    prediction whose noise shrinks as the window goes on, and a success probability that is high
    for the pose of y's region and falls as the move starts later. State (T, 3): time in the
    window [s], predicted y [m], its standard deviation [m]."""
    rng = np.random.default_rng(seed)
    out = []
    frac = np.arange(T) / T
    for _ in range(n_episodes):
        y = rng.uniform(-0.6, 0.6)
        region = 0 if y < -0.25 else (2 if y > 0.25 else 1)
        sd = 0.35 * (1.0 - frac) + 0.02
        pred = y + sd * rng.normal(size=T)
        p = np.where(np.arange(3)[None, :] == region, 0.92 * (1.0 - frac[:, None] ** 3), 0.2)
        outcomes = np.where(rng.uniform(size=(T, 3, R)) < p[:, :, None], 1, -1).astype(np.int8)
        out.append(eps.Episode(np.c_[frac * T / 60.0, pred, sd], outcomes))
    return out


def run(Ks=(50, 100, 200), online_updates: int = 200) -> dict:
    """Every figure with the default BLAS threads, and again with one."""
    samples = eps.from_episodes(synthetic_episodes())
    out = {"samples": len(samples), "lspi_goal_s": LSPI_GOAL_S, "online_goal_ms": ONLINE_GOAL_MS,
           "default BLAS threads": _run(samples, Ks, online_updates)}
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        out["1 BLAS thread"] = _run(samples, Ks, online_updates)
    return out


def _run(samples, Ks, online_updates: int) -> dict:
    rows = []
    basis = result = None
    for K in Ks:
        t0 = time.monotonic()
        b = RbfBasis.fit(samples.table, K, 1.0)
        basis = RbfBasis(b.offset, b.scale, b.centres, centre_spacing(b.centres))
        t1 = time.monotonic()
        result = lspi.lspi(basis, samples)
        rows.append({"K": K, "kmeans_s": t1 - t0, "lspi_s": time.monotonic() - t1, "iterations": result.iterations,
                     "converged": result.converged, "delta": result.delta})
    online = online_lstdq.OnlineLstdq.from_lspi(basis, samples, result)
    rng = np.random.default_rng(1)
    probe = samples.table[rng.integers(len(samples.table), size=(online_updates, 2))]
    times = []
    for i in range(online_updates):
        a = int(rng.integers(4))
        t0 = time.perf_counter()
        if a == 0:
            online.step(probe[i, 0], 0, 0.0, probe[i, 1])
        else:
            online.step(probe[i, 0], a, 0.0, None, eps.S1 if rng.uniform() < 0.5 else eps.S0)
        times.append(time.perf_counter() - t0)
    return {"lspi": rows, "online_dim": basis.dim, "online_ms_median": 1e3 * float(np.median(times)),
            "online_ms_p99": 1e3 * float(np.percentile(times, 99)), "online_vs_direct_max_abs": online.check()}


def format_result(r: dict) -> str:
    met = lambda ok: "met" if ok else "NOT met"
    lines = [f"{r['samples']} samples (500 episodes x 40 steps x (1 + 3 x 5) + 2)"]
    for setting in ("default BLAS threads", "1 BLAS thread"):
        if setting not in r:
            continue
        x = r[setting]
        lines.append(f"{setting}:")
        for row in x["lspi"]:
            lines.append(f"  LSPI K {row['K']:>3}: k-means {row['kmeans_s']:.1f} s, LSPI {row['lspi_s']:.2f} s "
                         f"({row['iterations']} iterations, converged {row['converged']}, |w - w'| {row['delta']:.1e}); "
                         f"goal < {r['lspi_goal_s']:g} s: {met(row['lspi_s'] < r['lspi_goal_s'])}")
        lines.append(f"  Online LSTD-Q update + solve, dim phi {x['online_dim']}: median {x['online_ms_median']:.2f} ms, "
                     f"p99 {x['online_ms_p99']:.2f} ms (goal <= {r['online_goal_ms']:g} ms on the median: "
                     f"{met(x['online_ms_median'] <= r['online_goal_ms'])}); kept inverse vs direct solve: "
                     f"max |dw| {x['online_vs_direct_max_abs']:.1e}")
    return "\n".join(lines)


if __name__ == "__main__":
    print(format_result(run()))
