"""The target predictor: X and Z of the hitting point, one PIC sparse GP each (sparse_gp.py),
sharing the standardisation, the inducing inputs and the blocks; and its file.

A model file is the LCM encoding of ``gp_target_model_t`` (msgs/gp_target_model_t.lcm), the
message ``ttbot gp push`` sends: ttbot-rt checks a file and a push alike. It holds the training
samples and hyperparameters, not the precomputed matrices (a few MB less on the wire); both
this module and ttbot-rt (cpp/prediction/gp_target_predictor.h) rebuild those from it, and the
tests hold the two predictions equal to 1e-9.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Tuple, Union

import numpy as np

from ttbot.anticipation import model_file
from ttbot.anticipation.calibration import MAX_BINS, Calibration
from ttbot.anticipation.kernel import Hyper, Standardiser
from ttbot.anticipation.model_file import ModelFileError
from ttbot.anticipation.sparse_gp import DEFAULT_JITTER, Partition, PicAxis
from ttbot.dataset import loader

AXES = ("X", "Z")  # world y and z on the robot's hitting plane
FEATURES_STROKE = 1  # gp_target_model_t.FEATURES_STROKE: loader.FEATURES, in order
FEATURES_STROKE_SWING = 2  # and the time since the perceived swing start (samples.FEATURE_NAMES)
N_INPUTS = {FEATURES_STROKE: len(loader.FEATURES), FEATURES_STROKE_SWING: len(loader.FEATURES) + 1}


@dataclass
class TargetModel:
    standardiser: Standardiser
    part: Partition
    U: np.ndarray  # (n, d) standardised training inputs
    Y: np.ndarray  # (n, 2) training targets [m]
    y_mean: np.ndarray  # (2,)
    hypers: Tuple[Hyper, Hyper]
    jitter: float
    n_strokes: int
    axes: Optional[List[PicAxis]] = None
    calibration: Optional[Calibration] = None  # the phase-dependent variance scale (calibration.py)

    def __post_init__(self):
        if self.axes is None:
            self.axes = [PicAxis.fit(self.U, self.Y[:, a], self.hypers[a], self.part, float(self.y_mean[a]), self.jitter)
                         for a in range(2)]

    @property
    def n_inducing(self) -> int:
        return len(self.part.inducing)

    @property
    def feature_set(self) -> int:
        return FEATURES_STROKE_SWING if self.U.shape[1] == N_INPUTS[FEATURES_STROKE_SWING] else FEATURES_STROKE

    def prior(self):
        """What the model answers before a swing is seen: its prior mean and variance."""
        return self.y_mean.copy(), np.array([h.signal_var + h.noise_var for h in self.hypers])

    def predict(self, X: np.ndarray):
        """Means (q, 2) and variances (q, 2) [m, m^2] at raw input rows X (q, d). A row whose
        time since the swing start is NaN (none seen yet) gets the prior; a row with another
        input NaN (no observation) gets NaN. The variances are calibrated (calibration.py) when
        the model has a calibration."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        mean, var = np.full((len(X), 2), np.nan), np.full((len(X), 2), np.nan)
        no_swing = np.zeros(len(X), bool)
        if self.feature_set == FEATURES_STROKE_SWING:
            no_swing = np.isnan(X[:, -1]) & np.isfinite(X[:, :-1]).all(1)
            mean[no_swing], var[no_swing] = self.prior()
        ok = np.isfinite(X).all(1)
        if ok.any():
            U = self.standardiser(X[ok])
            out = [ax.predict(U) for ax in self.axes]
            mean[ok], var[ok] = np.stack([m for m, _ in out], 1), np.stack([v for _, v in out], 1)
            if self.calibration is not None:
                var[ok] *= self.calibration.factors(U)
        return mean, var

    # --- the message / file -------------------------------------------------------------------

    def message(self, version: int = 0, utime: int = 0):
        from ttbot import models, msgs

        m = msgs.gp_target_model_t()
        m.utime, m.kind, m.version = int(utime), msgs.model_status_t.KIND_GP, int(version)
        m.feature_set = self.feature_set
        n, d = self.U.shape
        m.n_inputs, m.n_train, m.n_inducing, m.n_blocks = d, n, self.n_inducing, self.part.n_blocks
        m.n_strokes = int(self.n_strokes)
        m.input_mean = self.standardiser.mean.tolist()
        m.input_scale = self.standardiser.scale.tolist()
        m.train_u = self.U.tolist()
        m.block_of = self.part.block_of.astype(int).tolist()
        m.block_scale = self.part.scale.tolist()
        m.block_center = self.part.centers.tolist()
        m.inducing_u = self.part.inducing.tolist()
        m.target_mean = [float(v) for v in self.y_mean]
        m.train_y = self.Y.T.tolist()
        m.length_scale = [h.length_scale.tolist() for h in self.hypers]
        m.signal_var = [h.signal_var for h in self.hypers]
        m.noise_var = [h.noise_var for h in self.hypers]
        m.jitter = float(self.jitter)
        c = self.calibration
        m.n_var_bins = 0 if c is None else c.n_bins
        m.phase_bias = 0.0 if c is None else float(c.bias)
        m.phase_weights = [0.0] * d if c is None else [float(v) for v in c.weights]
        m.var_bin_start = [] if c is None else [float(v) for v in c.starts]
        m.var_scale = [[], []] if c is None else c.scale.tolist()
        m.checksum = models.checksum(models.gp_payload(m))
        return m

    def save(self, path: Union[str, Path], version: int = 0, utime: int = 0) -> Path:
        """Writes the model file atomically (a temporary file renamed over `path`)."""
        return model_file.write_atomic(path, self.message(version, utime).encode())

    @classmethod
    def from_message(cls, m) -> "TargetModel":
        check_message(m)
        d, n = m.n_inputs, m.n_train
        part = Partition(np.asarray(m.inducing_u, float).reshape(m.n_inducing, d),
                         np.asarray(m.block_of, np.int64), np.asarray(m.block_center, float).reshape(m.n_blocks, d),
                         np.asarray(m.block_scale, float), int(np.bincount(m.block_of).max()))
        hypers = tuple(Hyper(np.asarray(m.length_scale[a], float), float(m.signal_var[a]), float(m.noise_var[a]))
                       for a in range(2))
        cal = None
        if m.n_var_bins > 0:
            cal = Calibration(float(m.phase_bias), np.asarray(m.phase_weights, float),
                              np.asarray(m.var_bin_start, float), np.asarray(m.var_scale, float).reshape(2, m.n_var_bins))
        return cls(Standardiser(np.asarray(m.input_mean, float), np.asarray(m.input_scale, float)), part,
                   np.asarray(m.train_u, float).reshape(n, d), np.asarray(m.train_y, float).reshape(2, n).T,
                   np.asarray(m.target_mean, float), hypers, float(m.jitter), int(m.n_strokes), calibration=cal)

    @classmethod
    def load(cls, path: Union[str, Path]) -> "TargetModel":
        return cls.from_message(read_message(path))


def read_message(path: Union[str, Path]):
    from ttbot import msgs

    return model_file.read_message(path, msgs.gp_target_model_t)


def check_message(m) -> None:
    """The checks ttbot-rt makes of a model (cpp/wire/gp_model_message.h), in Python."""
    from ttbot import models

    if m.feature_set not in N_INPUTS:
        raise ModelFileError(f"feature_set {m.feature_set}: known are FEATURES_STROKE ({FEATURES_STROKE}) "
                             f"and FEATURES_STROKE_SWING ({FEATURES_STROKE_SWING})")
    if m.n_inputs != N_INPUTS[m.feature_set]:
        name = "FEATURES_STROKE" if m.feature_set == FEATURES_STROKE else "FEATURES_STROKE_SWING"
        raise ModelFileError(f"n_inputs {m.n_inputs}: {name} has {N_INPUTS[m.feature_set]} inputs")
    if m.n_train < 1 or m.n_inducing < 1 or not 1 <= m.n_blocks <= m.n_train:
        raise ModelFileError(f"sizes n_train {m.n_train}, n_inducing {m.n_inducing}, n_blocks {m.n_blocks} out of range")
    want = models.checksum(models.gp_payload(m))
    if m.checksum != want:
        raise ModelFileError(f"checksum {m.checksum} != payload's {want}")
    for name in ("input_mean", "input_scale", "train_u", "block_scale", "block_center", "inducing_u", "target_mean",
                 "train_y", "length_scale", "signal_var", "noise_var", "phase_bias", "phase_weights", "var_bin_start",
                 "var_scale"):
        v = np.asarray(getattr(m, name), float)
        if not np.isfinite(v).all():
            raise ModelFileError(f"{name} has a non-finite value at {np.argwhere(~np.isfinite(v))[0].tolist()}")
    for name in ("input_scale", "block_scale", "length_scale", "signal_var", "noise_var", "var_scale"):
        if (np.asarray(getattr(m, name), float) <= 0).any():
            raise ModelFileError(f"{name} must be > 0")
    if not 0 <= m.n_var_bins <= MAX_BINS:
        raise ModelFileError(f"n_var_bins {m.n_var_bins} is out of range [0, {MAX_BINS}]")
    if m.n_var_bins > 1 and not (np.diff(np.asarray(m.var_bin_start, float)) > 0).all():
        raise ModelFileError("var_bin_start must increase strictly")
    if not (np.isfinite(m.jitter) and m.jitter >= 0):
        raise ModelFileError(f"jitter {m.jitter} must be >= 0")
    b = np.asarray(m.block_of)
    if ((b < 0) | (b >= m.n_blocks)).any():
        raise ModelFileError(f"block_of has values outside 0..{m.n_blocks - 1}")
    empty = np.flatnonzero(np.bincount(b, minlength=m.n_blocks) == 0)
    if len(empty):
        raise ModelFileError(f"block {int(empty[0])} has no samples")

