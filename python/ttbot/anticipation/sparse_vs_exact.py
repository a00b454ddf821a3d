"""The sparse predictor against the exact GP: error and query time against the budget B, and
query time against the size of the knowledge base.

Both use the hyperparameters fitted on the knowledge base (so only the approximation differs),
are trained on the knowledge base's samples (samples.TRAIN_TIMES) and queried at the held-out
strokes (the test and other players' sets) at every time of samples.EVAL_TIMES.

- budget sweep: for each B, RMS of (sparse mean - exact mean) per axis, mean |X error| of each,
  and the time of one query (mean and variance of both axes, one query at a time, as in the
  loop; median over the queries, in Python); the last row, B = N, is the exact GP itself;
- scaling: the knowledge base grown by ``fit.update`` with new strokes (the ``more_strokes``
  set) to 600, 1200 and 2400 strokes; the sparse model's query time (fixed B and block bound)
  against the exact GP's, whose query is a triangular solve with its n x n Cholesky factor. The
  exact GP's factor is computed up to `exact_max_n` samples; beyond, its query is timed with a
  triangular solve of the same size on a stand-in factor (the values do not change the work),
  and the row says so.
"""

from __future__ import annotations

import logging
import time
from typing import Dict, List, Optional, Sequence

import numpy as np
import scipy.linalg as sla

from ttbot.anticipation import fit as gp_fit
from ttbot.anticipation import samples as smp
from ttbot.anticipation.exact_gp import ExactGP
from ttbot.anticipation.kernel import se_ard
from ttbot.anticipation.target_model import TargetModel

logger = logging.getLogger(__name__)


def query_time(predict, Xq: np.ndarray, repeat: int = 200) -> float:
    """Median seconds of one single-row query, over up to `repeat` rows of Xq spread evenly."""
    rows = Xq[np.linspace(0, len(Xq) - 1, min(repeat, len(Xq))).astype(int)]
    ts = []
    for x in rows:
        t0 = time.perf_counter()
        predict(x[None, :])
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


class _Exact:
    """Both axes' exact GPs on standardised inputs."""

    def __init__(self, model: TargetModel):
        self.st = model.standardiser
        self.gps = [ExactGP.fit(model.U, model.Y[:, a], model.hypers[a], float(model.y_mean[a])) for a in range(2)]

    def predict(self, X):
        U = self.st(X)
        out = [g.predict(U) for g in self.gps]
        return np.stack([m for m, _ in out], 1), np.stack([v for _, v in out], 1)


def budget_sweep(model: TargetModel, held_out: smp.Samples, budgets: Sequence[int],
                 opt: gp_fit.FitOptions = gp_fit.FitOptions()) -> dict:
    """Each B's sparse model is built as ``fit`` builds the model (gp_fit.sparse_partition: blocks
    of at most opt.max_block, inducing inputs searched for opt.inducing_iters iterations)."""
    exact = _Exact(model)
    m_ex, _ = exact.predict(held_out.X)
    rows = []
    for B in [b for b in budgets if b < len(model.U)]:
        part = gp_fit.sparse_partition(model.U, model.Y, model.y_mean, model.hypers, opt, budget=int(B))
        sparse = TargetModel(model.standardiser, part, model.U, model.Y, model.y_mean, model.hypers, model.jitter,
                             model.n_strokes)
        m_sp, _ = sparse.predict(held_out.X)
        rows.append({"B": int(min(B, len(model.U))), "whole_set": bool(B >= len(model.U)),
                     "rms_vs_exact_cm": (100 * np.sqrt(((m_sp - m_ex) ** 2).mean(0))).tolist(),
                     "x_error_cm": float(100 * np.abs(m_sp[:, 0] - held_out.Y[:, 0]).mean()),
                     "query_us": 1e6 * query_time(sparse.predict, held_out.X)})
        logger.info("B = %d: RMS vs exact %s cm, %.0f us per query", rows[-1]["B"], rows[-1]["rms_vs_exact_cm"],
                    rows[-1]["query_us"])
    # B = N: the inducing inputs are the samples, and PIC is the exact GP (test_gp.py holds it);
    # its row is the exact GP's, not recomputed through an N x N whitening.
    exact_us = 1e6 * query_time(exact.predict, held_out.X)
    rows.append({"B": int(len(model.U)), "whole_set": True, "rms_vs_exact_cm": [0.0, 0.0],
                 "x_error_cm": float(100 * np.abs(m_ex[:, 0] - held_out.Y[:, 0]).mean()), "query_us": exact_us})
    return {"n_train": int(len(model.U)), "max_block": int(opt.max_block), "inducing_iters": int(opt.inducing_iters),
            "exact_x_error_cm": float(100 * np.abs(m_ex[:, 0] - held_out.Y[:, 0]).mean()),
            "exact_query_us": exact_us, "sweep": rows}


def _exact_query_time(model: TargetModel, Xq: np.ndarray, exact_max_n: int) -> Dict[str, object]:
    n = len(model.U)
    if n <= exact_max_n:
        return {"exact_query_us": 1e6 * query_time(_Exact(model).predict, Xq, 100), "exact_factor": "true"}
    # Stand-in factor of the same size: a well-conditioned lower-triangular matrix (see module doc).
    rng = np.random.default_rng(0)
    L = np.tril(rng.normal(0.0, 1.0 / n, (n, n)))
    np.fill_diagonal(L, 1.0)
    U = model.U
    alphas = [rng.normal(size=n) for _ in range(2)]

    def predict(X):
        u = model.standardiser(X)
        for a in range(2):
            k = se_ard(u, U, model.hypers[a])[0]
            _ = k @ alphas[a]
            v = sla.solve_triangular(L, k, lower=True, check_finite=False)
            _ = v @ v
    return {"exact_query_us": 1e6 * query_time(predict, Xq, 100), "exact_factor": "stand-in of the same size"}


def scaling(model: TargetModel, more: smp.Samples, held_out: smp.Samples, sizes: Sequence[int] = (600, 1200, 2400),
            exact_max_n: int = 8000, base_exact_query_us: Optional[float] = None) -> List[dict]:
    """Query times as the knowledge base grows to each size (in strokes) with `more`'s strokes.
    `base_exact_query_us`: the exact GP's query time at `model` itself, when already measured
    (budget_sweep's), so its N x N factor is not computed a second time."""
    out = []
    strokes = np.unique(more.stroke)
    for size in sizes:
        extra = size - model.n_strokes
        if extra < 0:
            continue
        if extra > len(strokes):
            logger.warning("only %d new strokes: the knowledge base cannot reach %d", len(strokes), size)
            break
        grown = gp_fit.update(model, more.take(np.isin(more.stroke, strokes[:extra]))) if extra else model
        row = {"strokes": int(grown.n_strokes), "n_train": int(len(grown.U)), "n_blocks": int(grown.part.n_blocks),
               "largest_block": int(grown.axes[0].max_block),
               "sparse_query_us": 1e6 * query_time(grown.predict, held_out.X)}
        if extra == 0 and base_exact_query_us is not None:
            row.update(exact_query_us=base_exact_query_us, exact_factor="true")
        else:
            row.update(_exact_query_time(grown, held_out.X, exact_max_n))
        logger.info("%d strokes: sparse %.0f us, exact %.0f us (%s)", size, row["sparse_query_us"],
                    row["exact_query_us"], row["exact_factor"])
        out.append(row)
    return out


def format_report(sweep: Optional[dict], scale: Optional[List[dict]]) -> str:
    lines = []
    if sweep:
        lines.append(f"sparse vs exact, {sweep['n_train']} training samples, blocks <= {sweep['max_block']}: "
                     f"exact |X error| {sweep['exact_x_error_cm']:.2f} cm, exact query {sweep['exact_query_us']:.0f} us")
        lines.append("      B  RMS vs exact X, Z [cm]  |X error| [cm]  query [us]")
        for r in sweep["sweep"]:
            lines.append(f"{r['B']:>7}  {r['rms_vs_exact_cm'][0]:>10.3f} {r['rms_vs_exact_cm'][1]:>10.3f}"
                         f"  {r['x_error_cm']:>14.2f}  {r['query_us']:>10.0f}{'  (whole set)' if r['whole_set'] else ''}")
    if scale:
        lines.append("knowledge base [strokes]  samples  blocks  sparse query [us]  exact query [us]")
        for r in scale:
            lines.append(f"{r['strokes']:>24}  {r['n_train']:>7}  {r['n_blocks']:>6}  {r['sparse_query_us']:>17.0f}"
                         f"  {r['exact_query_us']:>16.0f}{'' if r['exact_factor'] == 'true' else '  (' + r['exact_factor'] + ')'}")
    return "\n".join(lines)
