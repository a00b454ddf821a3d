"""The striking-point database and its update (Huang et al., IROS 2015, Sec. II-A and II-B;
ALGORITHMS.md part B), in NumPy.

D holds N <= U_N entries (p^i, R^i), a striking position [m] and its reward; the kernel is eq. (4)
on positions (the paper stores positions only, so f_h is f_p of eq. 12):

    f(a, b) = exp{-1/2 (a - b)^T Sigma_h (a - b)},  Sigma_h = diag(sigma_h_inv2)     (eq. 4)

:meth:`Database.estimate` is eqs. (3), (5), (6) (the reference of ttbot-rt's
prediction/striking_database.h, which a test holds equal to it), :meth:`Database.update` the
database update of Sec. II-B:

1. N < U_N: append (p*, R*);
2. N = U_N: i = the nearest entry, f(p^i, p*) >= f(p^j, p*) for all j (eq. 8; ties to the first);
   (p*, R*) replaces (p^i, R^i) if
       sum_k f(p^k, p^i) - f(p^i, p^i) >= sum_k f(p^k, p*) - f(p^i, p*)               (eq. 9)
   i.e. if entry i is at least as crowded by the others as p* would be; otherwise it is not stored.

A database goes to ttbot-rt as a ``striking_model_t`` (msgs/striking_model_t.lcm, TT_MODEL_STRIKING)
and is stored as that message's LCM encoding: :meth:`Database.message`, :meth:`Database.save`
(atomic: temporary file, fsync, rename) and :meth:`Database.load`, which makes ttbot-rt's checks
(``_core.decode_striking_model``: NaN, a wrong dimension, more than U_N entries are refused with
the reason).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

import numpy as np

DEFAULT_CAPACITY = 100  # U_N, the paper's experiment
DEFAULT_SIGMA_H_INV2 = (100.0, 100.0, 100.0)  # [1/m^2]: a 10 cm kernel width per axis (the paper gives none)
DEFAULT_GAMMA = 0.25  # gamma of eq. (6) (the paper gives none)


@dataclass
class Database:
    capacity: int = DEFAULT_CAPACITY
    sigma_h_inv2: np.ndarray = field(default_factory=lambda: np.array(DEFAULT_SIGMA_H_INV2))
    gamma: float = DEFAULT_GAMMA
    positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    rewards: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self):
        self.sigma_h_inv2 = np.asarray(self.sigma_h_inv2, float)
        self.positions = np.asarray(self.positions, float).reshape(-1, 3)
        self.rewards = np.asarray(self.rewards, float).reshape(-1)
        if int(self.capacity) < 1:
            raise ValueError(f"capacity (U_N) {self.capacity} must be >= 1")
        if self.sigma_h_inv2.shape != (3,) or not (np.isfinite(self.sigma_h_inv2).all() and (self.sigma_h_inv2 > 0).all()):
            raise ValueError("sigma_h_inv2 must be 3 finite values > 0 (the diagonal of Sigma_h)")
        if not (np.isfinite(self.gamma) and self.gamma >= 0):
            raise ValueError(f"gamma {self.gamma} must be finite and >= 0 (0: no exploration)")
        if len(self.positions) != len(self.rewards):
            raise ValueError(f"{len(self.positions)} positions and {len(self.rewards)} rewards")
        if len(self.positions) > self.capacity:
            raise ValueError(f"{len(self.positions)} entries, more than U_N = {self.capacity}")
        if not (np.isfinite(self.positions).all() and np.isfinite(self.rewards).all()):
            raise ValueError("the entries must be finite")

    @property
    def N(self) -> int:
        return len(self.rewards)

    def kernel(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """f(a, b) (eq. 4) for rows a (n, 3) against rows b (m, 3): (n, m)."""
        d = np.asarray(a, float)[:, None, :] - np.asarray(b, float)[None, :, :]
        return np.exp(-0.5 * np.einsum("nmk,k,nmk->nm", d, self.sigma_h_inv2, d))

    def estimate(self, queries: np.ndarray):
        """(mu, c, var) at query positions (q, 3): eqs. (3), (5), (6); mu = 1 and c = 0 where the
        database is empty or every kernel value underflows (the paper's empty-database value)."""
        q = np.atleast_2d(np.asarray(queries, float))
        mu, c = np.ones(len(q)), np.zeros(len(q))
        if self.N:
            f = self.kernel(q, self.positions)
            s = f.sum(1)
            ok = s > 0
            mu[ok] = (f[ok] @ self.rewards) / s[ok]
            c = f.max(1)
        var = self.gamma * (1 - self.N / self.capacity) ** 2 * (1 - c) ** 2
        return mu, c, var

    def update(self, p: np.ndarray, reward: float) -> str:
        """Sec. II-B with (p*, R*); returns "appended", "replaced <i>" or "not stored"."""
        p = np.asarray(p, float).reshape(3)
        if not (np.isfinite(p).all() and np.isfinite(reward)):
            raise ValueError("the new entry must be finite")
        if self.N < self.capacity:
            self.positions = np.vstack([self.positions, p])
            self.rewards = np.r_[self.rewards, float(reward)]
            return "appended"
        to_new = self.kernel(self.positions, p[None, :])[:, 0]  # f(p^k, p*)
        i = int(np.argmax(to_new))  # eq. (8)
        among = self.kernel(self.positions, self.positions[i:i + 1])[:, 0]  # f(p^k, p^i)
        if among.sum() - among[i] >= to_new.sum() - to_new[i]:  # eq. (9)
            self.positions[i] = p
            self.rewards[i] = float(reward)
            return f"replaced {i}"
        return "not stored"

    # --- the message / file -------------------------------------------------------------------

    def message(self, version: int, utime: Optional[int] = None):
        """The striking_model_t of this database, header stamped (kind, version, checksum)."""
        import time

        from ttbot import models, msgs

        m = msgs.striking_model_t()
        m.kind = msgs.model_status_t.KIND_STRIKING
        m.version = int(version)
        m.utime = time.time_ns() // 1000 if utime is None else int(utime)
        m.capacity = int(self.capacity)
        m.n_entries = self.N
        m.dim = 3
        m.positions = [[float(x) for x in row] for row in self.positions]
        m.rewards = [float(r) for r in self.rewards]
        m.sigma_h_inv2 = [float(x) for x in self.sigma_h_inv2]
        m.gamma = float(self.gamma)
        m.checksum = models.checksum(models.striking_payload(m))
        return m

    @classmethod
    def decode(cls, data: bytes) -> "Database":
        """From an encoded striking_model_t, with ttbot-rt's checks (ValueError: its reason)."""
        from ttbot import _core

        d = _core.decode_striking_model(bytes(data))
        return cls(capacity=int(d["capacity"]), sigma_h_inv2=np.asarray(d["sigma_h_inv2"]), gamma=float(d["gamma"]),
                   positions=np.asarray(d["positions"]).reshape(-1, 3), rewards=np.asarray(d["rewards"]).reshape(-1))

    def save(self, path: Union[str, Path], version: int = 0) -> Path:
        """Writes the encoded message atomically (a killed writer leaves the old file or the new)."""
        from ttbot.dataset import table as tbl

        path = Path(path)
        tbl.write_atomic(path, self.message(version, utime=0).encode())
        return path

    @classmethod
    def load(cls, path: Union[str, Path]) -> "Database":
        data = Path(path).read_bytes()
        try:
            return cls.decode(data)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None
