"""The inducing inputs by Titsias's bound (inducing.py): the bound against a dense computation,
its gradient against finite differences, and the search against the exact GP."""

import numpy as np
import pytest

from ttbot.anticipation import inducing, sparse_gp
from ttbot.anticipation.exact_gp import ExactGP
from ttbot.anticipation.kernel import Hyper, se_ard

JITTER = 1e-6


def _problem(n=120, d=3, B=10, seed=0):
    rng = np.random.default_rng(seed)
    U = rng.normal(size=(n, d))
    y = np.sin(1.5 * U[:, 0]) + 0.3 * U[:, 1] + 0.1 * rng.normal(size=n)
    h = Hyper(np.array([0.8, 1.5, 3.0])[:d], 1.2, 0.05)
    return U, y - y.mean(), h, rng.normal(size=(B, d)), rng


def _dense_neg_bound(Z, U, y, h):
    Kuu = se_ard(Z, Z, h) + JITTER * h.signal_var * np.eye(len(Z))
    Kuf = se_ard(Z, U, h)
    Q = Kuf.T @ np.linalg.solve(Kuu, Kuf)
    C = Q + h.noise_var * np.eye(len(U))
    _, logdet = np.linalg.slogdet(C)
    trace = len(U) * h.signal_var - np.trace(Q)
    return 0.5 * y @ np.linalg.solve(C, y) + 0.5 * logdet + 0.5 * len(y) * np.log(2 * np.pi) + 0.5 * trace / h.noise_var


def test_the_bound_equals_the_dense_computation_and_lies_below_the_exact_likelihood():
    U, y, h, Z, _ = _problem()
    v, _ = inducing.neg_bound(Z, U, y, h, JITTER)
    assert abs(v - _dense_neg_bound(Z, U, y, h)) < 1e-8 * max(1.0, abs(v))
    K = se_ard(U, U, h) + h.noise_var * np.eye(len(U))
    _, logdet = np.linalg.slogdet(K)
    exact_nll = 0.5 * y @ np.linalg.solve(K, y) + 0.5 * logdet + 0.5 * len(y) * np.log(2 * np.pi)
    assert v > exact_nll  # F <= log p(y)
    # and with every sample inducing, F is the exact log likelihood (jitter aside)
    assert inducing.neg_bound(U, U, y, h, 1e-10)[0] == pytest.approx(exact_nll, abs=1e-4)


def test_the_bound_gradient_in_the_inducing_inputs_matches_finite_differences():
    U, y, h, Z, _ = _problem()
    _, g = inducing.neg_bound(Z, U, y, h, JITTER)
    eps, fd = 1e-6, np.zeros_like(Z)
    for j in range(Z.shape[0]):
        for k in range(Z.shape[1]):
            E = np.zeros_like(Z)
            E[j, k] = eps
            fd[j, k] = (inducing.neg_bound(Z + E, U, y, h, JITTER)[0]
                        - inducing.neg_bound(Z - E, U, y, h, JITTER)[0]) / (2 * eps)
    np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-5)


def test_the_search_brings_the_sparse_mean_towards_the_exact_one():
    """From fifteen inducing inputs crowded in one corner, and from the k-means centres the fit
    starts at: the search raises the bound and brings the sparse mean nearer the exact GP's."""
    U, y, h, _, rng = _problem(n=300, B=15, seed=1)
    part = sparse_gp.partition(U, 15, 10, h.length_scale)  # k-means blocks, as the fit makes them
    crowded = 2.5 + 0.1 * rng.normal(size=(15, 3))
    ex = ExactGP.fit(U, y, h, 0.0)
    Uq = rng.normal(size=(300, 3))

    def rms(Z):
        pic = sparse_gp.PicAxis.fit(U, y, h, sparse_gp.Partition(Z, part.block_of, part.centers, part.scale, 10),
                                    0.0, JITTER)
        return np.sqrt(np.mean((pic.predict(Uq, return_var=False) - ex.predict(Uq, return_var=False)) ** 2))

    def nll(Z):
        return inducing.neg_bound(Z, U, y, h, JITTER)[0]

    for name, Z0, drop in (("crowded", crowded, 0.6), ("k-means", part.inducing, 0.9)):
        Z = inducing.optimise(Z0, U, y[:, None], np.zeros(1), [h], JITTER, 100)
        print(f"{name}: -F {nll(Z0):.1f} -> {nll(Z):.1f}; RMS from the exact mean {rms(Z0):.4f} -> {rms(Z):.4f}")
        assert nll(Z) < nll(Z0) - 1
        assert rms(Z) < drop * rms(Z0)
    # no iterations: the start, untouched
    assert inducing.optimise(crowded, U, y[:, None], np.zeros(1), [h], JITTER, 0) is crowded
