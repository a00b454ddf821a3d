"""Two valid models of every kind ttbot-rt accepts, for the soak's periodic pushes.

The soak pushes each kind in turn, alternating between its two variants, with strictly
increasing versions (ttbot-rt refuses a version that is not newer), so every push is a real
swap: a new model built, checked and handed to the loop, the old one freed. What the variants
predict does not matter to the soak; that they are valid does: every push must be accepted.

- racket_tracker: the shipped CRF model (``_core.default_racket_tracker_model_path()``), and the
  same with a confidence radius one pixel wider;
- gp: two small PIC models (80 samples, 16 inducing inputs) fitted to smooth synthetic targets
  around the middle of the hitting plane, two seeds;
- policy: an RBF policy over the time since the swing that waits, then moves (the shape of
  tests/python/test_policy_core's hand-made one), with two switch times;
- striking: a database of 30 striking points in the hitting workspace with rewards, two seeds.

With the default configuration (fixed pose, virtual-plane selector) the gp, policy and striking
models are swapped in and checked but do not steer play; the racket tracker is used on images.
"""

from __future__ import annotations

from typing import Dict, List

import numpy as np

from ttbot import models

KINDS = ("racket_tracker", "gp", "policy", "striking")


def _racket_tracker(variant: int) -> dict:
    from ttbot import _core

    model = models.kind("racket_tracker").load(_core.default_racket_tracker_model_path())
    model = dict(model)
    model["confidence_radius_px"] = float(model["confidence_radius_px"]) + variant
    return model


def _gp(variant: int) -> dict:
    from ttbot.anticipation.kernel import Hyper, Standardiser
    from ttbot.anticipation.sparse_gp import DEFAULT_JITTER, partition
    from ttbot.anticipation.target_model import FEATURES_STROKE, N_INPUTS, TargetModel

    rng = np.random.default_rng(100 + variant)
    d, n = N_INPUTS[FEATURES_STROKE], 80
    X = rng.normal(size=(n, d))
    std = Standardiser.fit(X)
    U = std(X)
    Y = np.c_[0.3 * np.sin(U[:, 0]), 0.95 + 0.05 * np.cos(U[:, 1])] + 0.01 * rng.normal(size=(n, 2))
    hypers = (Hyper(np.full(d, 3.0), 0.05, 1e-4), Hyper(np.full(d, 3.0), 0.01, 1e-4))
    part = partition(U, n_inducing=16, max_block=16, scale=np.full(d, 3.0), seed=variant)
    tm = TargetModel(std, part, U, Y, Y.mean(0), hypers, DEFAULT_JITTER, n_strokes=n)
    return {"message": tm.message()}


def _policy(variant: int) -> dict:
    from ttbot.anticipation import policy_model
    from ttbot.anticipation.rbf_basis import RbfBasis

    t = np.linspace(0.0, 0.7, 15)
    basis = RbfBasis(np.zeros(1), np.ones(1), t[:, None], 0.05)
    K = len(t)
    w = np.zeros(4 * K + 2)
    w[:K] = np.where(t < 0.2 + 0.1 * variant, 1.0, 0.0)  # wait, then
    w[K:2 * K] = 0.5  # forehand
    w[2 * K:3 * K] = np.where(t > 0.45, 0.8, 0.0)  # middle
    w[-2:] = [-1.0, 1.0]
    return {"message": policy_model.PolicyModel((0,), basis, w).message()}


def _striking(variant: int) -> dict:
    from ttbot.striking.database import Database

    rng = np.random.default_rng(200 + variant)
    n = 30
    positions = np.c_[rng.uniform(-1.7, -1.5, n), rng.uniform(-0.7, 0.7, n), rng.uniform(0.85, 1.3, n)]
    db = Database(positions=positions, rewards=rng.uniform(0.5, 1.0, n))
    return {"message": db.message(version=0, utime=0)}


_BUILDERS = {"racket_tracker": _racket_tracker, "gp": _gp, "policy": _policy, "striking": _striking}


def variants() -> Dict[str, List[dict]]:
    """kind -> its two model dicts (ttbot.models' form), ready for models.message()."""
    return {k: [_BUILDERS[k](0), _BUILDERS[k](1)] for k in KINDS}
