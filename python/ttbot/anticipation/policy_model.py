"""The learned reaction policy as ttbot-rt runs it (cpp/decision/lspi_policy.h), and its file.

A :class:`PolicyModel` is the Q function of rbf_basis.py (basis + weights from lspi.py or
online_lstdq.py) over a state made of chosen entries of the decision state, the 27-entry vector
every TT_DECISION carries (decision_t.state; cpp/decision/decision_state.h, :data:`STATE_NAMES`),
plus the exploration probability epsilon of Algorithm 2 (0: greedy).

A model file is the LCM encoding of ``policy_model_t`` (msgs/policy_model_t.lcm), the message
``ttbot model push policy`` sends and ``strike.policy_model`` names at start: ttbot-rt checks a
file and a push alike (cpp/wire/policy_model_message.h; :func:`check_message` makes the same
checks here), and tests/python/test_policy_core.py holds the two Q functions equal to 1e-12.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Union

import numpy as np

from ttbot.anticipation import model_file
from ttbot.anticipation.episodes import N_ACTIONS
from ttbot.anticipation.lstdq import check_weights
from ttbot.anticipation.model_file import ModelFileError
from ttbot.anticipation.rbf_basis import RbfBasis, greedy

#: decision_t.state, in order (cpp/decision/decision_state.h).
STATE_NAMES = ("time_since_swing", "swing_seen", "target_valid", "target_mean_x", "target_mean_z", "target_var_x",
               "target_var_z", "racket_seen", "racket_x", "racket_y", "racket_z", "racket_nx", "racket_ny",
               "racket_nz", "racket_vx", "racket_vy", "racket_vz", "racket_confidence", "ball_seen", "ball_x",
               "ball_y", "ball_z", "ball_vx", "ball_vy", "ball_vz", "time_since_incoming", "phase")
STATE_SIZE = len(STATE_NAMES)
#: The paper's state, "the prediction of the target with associated uncertainty" and where the
#: window is: time since the swing, whether a prediction exists, its means and variances, and
#: the time since the incoming ball was first seen (the ball's state reaches the policy through
#: these; RBFs over all 27 entries would need far more centres).
DEFAULT_STATE_INDEX = (0, 2, 3, 4, 5, 6, 25)


@dataclass
class PolicyModel:
    state_index: np.ndarray  # (n,) entries of the decision state, distinct
    basis: RbfBasis
    weights: np.ndarray  # (4K + 2,)
    epsilon: float = 0.0
    n_samples: int = 0

    def __post_init__(self):
        self.state_index = np.asarray(self.state_index, np.int64)
        idx = self.state_index
        if idx.ndim != 1 or len(idx) != self.basis.n:
            raise ValueError(f"state_index has shape {idx.shape}, the basis has {self.basis.n} dimensions")
        if ((idx < 0) | (idx >= STATE_SIZE)).any() or len(set(idx.tolist())) != len(idx):
            raise ValueError(f"state_index must be distinct entries of the decision state (0..{STATE_SIZE - 1})")
        self.basis.check()
        self.weights = check_weights(self.basis, self.weights, "weights")
        if not 0.0 <= self.epsilon <= 1.0:
            raise ValueError(f"epsilon {self.epsilon} must be in [0, 1]")

    def states(self, decision_states: np.ndarray) -> np.ndarray:
        """The model's state (N, n) of decision states (N, 27)."""
        X = np.atleast_2d(np.asarray(decision_states, float))
        if X.shape[1] != STATE_SIZE:
            raise ValueError(f"decision states must be (N, {STATE_SIZE}), got shape {X.shape}")
        return X[:, self.state_index]

    def q(self, decision_states: np.ndarray) -> np.ndarray:
        """Q^(s, a) (N, 4) of decision states (N, 27)."""
        return self.basis.q(self.basis.psi(self.states(decision_states)), self.weights)

    def greedy(self, decision_states: np.ndarray) -> np.ndarray:
        """argmax_a Q^ (N,), ties to the lowest action; wait where no swing was seen yet
        (state entry 1 is 0), as ttbot-rt's policy (decision/lspi_policy.h)."""
        X = np.atleast_2d(np.asarray(decision_states, float))
        a = greedy(self.q(X))
        a[X[:, 1] == 0] = 0
        return a

    # --- the message / file -------------------------------------------------------------------

    def message(self, version: int = 0, utime: int = 0):
        from ttbot import models, msgs

        m = msgs.policy_model_t()
        m.utime, m.kind, m.version = int(utime), msgs.model_status_t.KIND_POLICY, int(version)
        m.n_state, m.n_centres, m.n_weights = self.basis.n, self.basis.K, self.basis.dim
        m.state_index = [int(i) for i in self.state_index]
        m.offset = [float(v) for v in self.basis.offset]
        m.scale = [float(v) for v in self.basis.scale]
        m.centres = np.asarray(self.basis.centres, float).tolist()
        m.sigma_s = float(self.basis.sigma)
        m.weights = [float(v) for v in self.weights]
        m.epsilon = float(self.epsilon)
        m.n_samples = int(self.n_samples)
        m.checksum = models.checksum(models.policy_payload(m))
        return m

    def save(self, path: Union[str, Path], version: int = 0, utime: int = 0) -> Path:
        """Writes the model file atomically (a temporary file renamed over `path`)."""
        return model_file.write_atomic(path, self.message(version, utime).encode())

    @classmethod
    def from_message(cls, m) -> "PolicyModel":
        check_message(m)
        basis = RbfBasis(np.asarray(m.offset, float), np.asarray(m.scale, float),
                         np.asarray(m.centres, float).reshape(m.n_centres, m.n_state), float(m.sigma_s))
        return cls(np.asarray(m.state_index), basis, np.asarray(m.weights, float), float(m.epsilon), int(m.n_samples))

    @classmethod
    def load(cls, path: Union[str, Path]) -> "PolicyModel":
        return cls.from_message(read_message(path))


def read_message(path: Union[str, Path]):
    from ttbot import msgs

    return model_file.read_message(path, msgs.policy_model_t)


def check_message(m) -> None:
    """The checks ttbot-rt makes of a model (cpp/wire/policy_model_message.h), in Python."""
    from ttbot import models

    if not 1 <= m.n_state <= STATE_SIZE:
        raise ModelFileError(f"n_state {m.n_state} is out of range [1, {STATE_SIZE}]")
    if m.n_centres < 1:
        raise ModelFileError(f"n_centres {m.n_centres} must be >= 1")
    if m.n_weights != N_ACTIONS * m.n_centres + 2:
        raise ModelFileError(f"n_weights {m.n_weights}: a basis of n_centres {m.n_centres} has 4 n_centres + 2 = "
                             f"{N_ACTIONS * m.n_centres + 2}")
    want = models.checksum(models.policy_payload(m))
    if m.checksum != want:
        raise ModelFileError(f"checksum {m.checksum} != payload's {want}")
    idx = list(m.state_index)
    bad = [i for i in idx if not 0 <= i < STATE_SIZE]
    if bad or len(set(idx)) != len(idx):
        raise ModelFileError(f"state_index {idx}: entries must be distinct, in 0..{STATE_SIZE - 1}")
    for name in ("offset", "scale", "centres", "sigma_s", "weights", "epsilon"):
        v = np.asarray(getattr(m, name), float)
        if not np.isfinite(v).all():
            raise ModelFileError(f"{name} has a non-finite value")
    if (np.asarray(m.scale) <= 0).any() or not m.sigma_s > 0:
        raise ModelFileError("scale and sigma_s must be > 0")
    if not 0.0 <= m.epsilon <= 1.0:
        raise ModelFileError(f"epsilon {m.epsilon} must be in [0, 1]")

