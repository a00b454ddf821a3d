"""The inducing inputs by the PITC likelihood (inducing.py): the likelihood against a dense
computation, its gradient against finite differences, and the search against the exact GP."""

import numpy as np

from ttbot.anticipation import inducing, sparse_gp
from ttbot.anticipation.exact_gp import ExactGP
from ttbot.anticipation.kernel import Hyper, se_ard

JITTER = 1e-6


def _problem(n=120, d=3, B=10, seed=0):
    rng = np.random.default_rng(seed)
    U = rng.normal(size=(n, d))
    y = np.sin(1.5 * U[:, 0]) + 0.3 * U[:, 1] + 0.1 * rng.normal(size=n)
    h = Hyper(np.array([0.8, 1.5, 3.0])[:d], 1.2, 0.05)
    blocks = np.array_split(rng.permutation(n), 7)
    return U, y - y.mean(), h, blocks, rng.normal(size=(B, d)), rng


def _dense_pitc_nll(Z, U, y, h, blocks):
    Kuu = se_ard(Z, Z, h) + JITTER * h.signal_var * np.eye(len(Z))
    Kuf = se_ard(Z, U, h)
    C = Kuf.T @ np.linalg.solve(Kuu, Kuf)
    for idx in blocks:  # the blocks keep the exact prior covariance
        C[np.ix_(idx, idx)] = se_ard(U[idx], U[idx], h) + h.noise_var * np.eye(len(idx))
    _, logdet = np.linalg.slogdet(C)
    return 0.5 * y @ np.linalg.solve(C, y) + 0.5 * logdet + 0.5 * len(y) * np.log(2 * np.pi)


def test_pitc_likelihood_equals_the_dense_computation():
    U, y, h, blocks, Z, _ = _problem()
    v, _ = inducing.pitc_nll(Z, U, y, h, blocks, JITTER)
    assert abs(v - _dense_pitc_nll(Z, U, y, h, blocks)) < 1e-8 * max(1.0, abs(v))


def test_pitc_gradient_in_the_inducing_inputs_matches_finite_differences():
    U, y, h, blocks, Z, _ = _problem()
    _, g = inducing.pitc_nll(Z, U, y, h, blocks, JITTER)
    eps, fd = 1e-6, np.zeros_like(Z)
    for j in range(Z.shape[0]):
        for k in range(Z.shape[1]):
            E = np.zeros_like(Z)
            E[j, k] = eps
            fd[j, k] = (inducing.pitc_nll(Z + E, U, y, h, blocks, JITTER)[0]
                        - inducing.pitc_nll(Z - E, U, y, h, blocks, JITTER)[0]) / (2 * eps)
    np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-6)


def test_the_search_brings_the_sparse_mean_towards_the_exact_one():
    """Fifteen inducing inputs crowded in one corner: the sparse mean is far from the exact GP's.
    After the search the likelihood is higher than with the k-means centres the fit starts from,
    and the mean nearer the exact one than both the crowded start's and the k-means centres'."""
    U, y, h, _, _, rng = _problem(n=300, B=15, seed=1)
    part = sparse_gp.partition(U, 15, 10, h.length_scale)  # k-means blocks, as the fit makes them
    blocks = part.members()
    Z0 = 2.5 + 0.1 * rng.normal(size=(15, 3))
    ex = ExactGP.fit(U, y, h, 0.0)
    Uq = rng.normal(size=(300, 3))

    def rms(Z):
        pic = sparse_gp.PicAxis.fit(U, y, h, sparse_gp.Partition(Z, part.block_of, part.centers, part.scale, 10),
                                    0.0, JITTER)
        return np.sqrt(np.mean((pic.predict(Uq, return_var=False) - ex.predict(Uq, return_var=False)) ** 2))

    def nll(Z):
        return inducing.pitc_nll(Z, U, y, h, blocks, JITTER)[0]

    Z = inducing.optimise(Z0, U, y[:, None], np.zeros(1), [h], blocks, JITTER, 100)
    print(f"NLL {nll(Z0):.1f} -> {nll(Z):.1f} (k-means {nll(part.inducing):.1f}); RMS from the exact mean "
          f"{rms(Z0):.4f} -> {rms(Z):.4f} (k-means {rms(part.inducing):.4f})")
    assert nll(Z) < nll(part.inducing) - 5
    assert rms(Z) < 0.6 * rms(Z0) and rms(Z) < 0.95 * rms(part.inducing)
    # no iterations: the start, untouched
    assert inducing.optimise(Z0, U, y[:, None], np.zeros(1), [h], blocks, JITTER, 0) is Z0
