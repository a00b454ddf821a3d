"""The GP target predictor's speed figures, side by side in one run (``ttbot bench``, step GP):

- the fit of both axes with their hyperparameters (fit.fit at its defaults) on a knowledge base of
  the paper's size, 600 strokes x 13 instants = 7800 samples of 16 inputs: goal <= 60 s;
- one query, X and Z, mean and variance, through ttbot-rt's C++ predictor (_core, one row at a
  time) against scikit-learn's ``GaussianProcessRegressor.predict(return_std=True)`` on the same
  training set and kernel (ConstantKernel * RBF(ARD) + WhiteKernel with the fitted
  hyperparameters, one regressor per axis, optimizer off): the ratio, goal >= 20x. ttbot-bench's
  gp_query stage times the C++ query inside its own loop (p99 goal <= 20 us).

The samples are synthetic (a smooth function of the inputs plus noise, fixed seed), so the bench
needs no data set; only sizes matter for the time.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

N_STROKES = 600
INSTANTS = 13
FIT_GOAL_S = 60.0
RATIO_GOAL = 20.0


def synthetic_samples(seed: int = 0):
    from ttbot.anticipation.samples import Samples

    rng = np.random.default_rng(seed)
    n = N_STROKES * INSTANTS
    X = np.c_[rng.normal(size=(n, 15)), rng.uniform(0.0, 0.45, n)]
    y = np.c_[0.45 * np.tanh(X[:, 3] + 2 * X[:, 15] * X[:, 7]) + 0.1 * X[:, 9],
              0.05 * np.sin(X[:, 10]) + 0.02 * X[:, 12]]
    return Samples(X, y + rng.normal(0.0, [0.05, 0.03], (n, 2)), np.repeat(np.arange(N_STROKES), INSTANTS),
                   np.zeros(n))


def run(queries: int = 200, sklearn_queries: int = 30) -> dict:
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    from ttbot import _core
    from ttbot.anticipation import fit
    from ttbot.anticipation.sparse_vs_exact import query_time

    s = synthetic_samples()
    t0 = time.monotonic()
    model = fit.fit(s, fit.FitOptions())
    fit_s = time.monotonic() - t0
    with tempfile.TemporaryDirectory() as d:
        cpp = _core.GpTargetPredictor.from_file(str(model.save(Path(d) / "bench.model")))
    rng = np.random.default_rng(1)
    Xq = s.X[rng.choice(len(s.X), queries, replace=False)] + rng.normal(0.0, 0.1, (queries, s.X.shape[1]))
    cpp_s = query_time(cpp.predict, Xq)

    regs = []
    t0 = time.monotonic()
    for a, h in enumerate(model.hypers):
        kernel = (ConstantKernel(h.signal_var, "fixed") * RBF(h.length_scale, "fixed") + WhiteKernel(h.noise_var, "fixed"))
        regs.append(GaussianProcessRegressor(kernel, alpha=0.0, optimizer=None).fit(model.U, model.Y[:, a] - model.y_mean[a]))
    sk_fit_s = time.monotonic() - t0

    def sk_predict(x):
        u = model.standardiser(x)
        return [r.predict(u, return_std=True) for r in regs]

    sk_s = query_time(sk_predict, Xq[:sklearn_queries])
    return {"n_train": int(len(model.U)), "n_inputs": int(model.U.shape[1]), "budget": model.n_inducing,
            "n_blocks": model.part.n_blocks, "largest_block": int(model.axes[0].max_block),
            "fit_s": fit_s, "fit_goal_s": FIT_GOAL_S, "fit_met": bool(fit_s <= FIT_GOAL_S),
            "cpp_query_us_median": 1e6 * cpp_s, "sklearn_query_us_median": 1e6 * sk_s,
            "sklearn_fit_s (no hyperparameters)": sk_fit_s,
            "ratio": sk_s / cpp_s, "ratio_goal": RATIO_GOAL, "ratio_met": bool(sk_s / cpp_s >= RATIO_GOAL)}


def format_result(r: dict) -> str:
    ok = lambda b: "met" if b else "NOT met"
    return (f"GP, {r['n_train']} samples x {r['n_inputs']} inputs, B {r['budget']}, {r['n_blocks']} blocks (<= "
            f"{r['largest_block']}):\n"
            f"  fit of both axes with hyperparameters: {r['fit_s']:.1f} s (goal <= {r['fit_goal_s']:g} s: {ok(r['fit_met'])})\n"
            f"  one query X and Z, mean and variance: C++ {r['cpp_query_us_median']:.1f} us (through Python), "
            f"scikit-learn {r['sklearn_query_us_median']:.0f} us: {r['ratio']:.0f}x "
            f"(goal >= {r['ratio_goal']:g}x: {ok(r['ratio_met'])})")
