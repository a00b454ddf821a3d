"""The reaction policy's learning (python/ttbot/anticipation/: episodes, rbf_basis, lstdq, lspi,
online_lstdq, policy_eval, policy_cv) against analytic backward induction, a per-sample loop of
eqs. (1)-(2), direct solves, and hand-computed outcomes."""

import numpy as np
import pytest

from ttbot.anticipation import episodes as eps
from ttbot.anticipation import lspi, lstdq, online_lstdq, policy_cv, policy_eval
from ttbot.anticipation.lspi_bench import synthetic_episodes
from ttbot.anticipation.rbf_basis import RbfBasis, centre_spacing


# --- an optimal-stopping chain with a known answer ----------------------------------------------

def _chain(T=6, R=10, seed=3):
    """One deterministic episode: state t at step t, moving to pose p at t succeeds in exactly
    q[t, p] R of the R repetitions (so the empirical means are q); q chosen without near-ties."""
    rng = np.random.default_rng(seed)
    while True:
        q = rng.integers(0, R + 1, size=(T, 3)) / R
        Qp = 2 * q - 1
        Qw = np.empty(T)
        V_next = -1.0  # waiting past the last step: failure
        for t in reversed(range(T)):
            Qw[t] = V_next
            V_next = max(Qw[t], Qp[t].max())
        Q = np.c_[Qw, Qp]
        top2 = np.sort(Q, axis=1)[:, -2:]
        if (top2[:, 1] - top2[:, 0] > 0.05).all() and (np.argmax(Q, 1) == 0).any():
            break
    outcomes = -np.ones((T, 3, R), np.int8)
    for t in range(T):
        for p in range(3):
            outcomes[t, p, rng.permutation(R)[:int(round(q[t, p] * R))]] = 1
    states = np.c_[np.arange(T, dtype=float)]
    return eps.Episode(states, outcomes), Q, q


def _tabular(states):
    b = RbfBasis.fit(states, len(states), 1e-3)  # centres = the states; exp(-1/(2e-6 s^2)) = 0 elsewhere
    return b


def test_lspi_on_a_tabular_chain_is_backward_induction():
    ep, Q_star, q = _chain()
    basis = _tabular(ep.states)
    np.testing.assert_array_equal(basis.psi(ep.states), np.eye(ep.T))  # really tabular
    res = lspi.lspi(basis, eps.from_episodes([ep]), ridge=0.0)
    assert res.converged
    Q = basis.q(basis.psi(ep.states), res.weights)
    np.testing.assert_allclose(Q, Q_star, atol=1e-10)
    np.testing.assert_allclose(res.weights[-2:], [-1.0, 1.0], atol=1e-12)
    optimal = np.argmax(Q_star, 1)
    np.testing.assert_array_equal(policy_eval.greedy_actions(basis, res.weights, [ep])[0], optimal)
    # and its success is the optimal value: (V(0) + 1) / 2 over the R repetitions
    assert policy_eval.greedy_success(basis, res.weights, [ep]).mean() == pytest.approx((Q_star[0].max() + 1) / 2)


def test_terminal_weights_stay_exact_under_a_large_ridge():
    ep, _, _ = _chain()
    res = lspi.lspi(_tabular(ep.states), eps.from_episodes([ep]), ridge=1e-1)
    np.testing.assert_allclose(res.weights[-2:], [-1.0, 1.0], atol=1e-12)


def test_convergence_is_reported_and_the_cap_respected():
    ep, _, _ = _chain()
    basis, samples = _tabular(ep.states), eps.from_episodes([ep])
    full = lspi.lspi(basis, samples, ridge=0.0)
    assert full.converged and full.delta < lspi.DEFAULT_TOL and full.iterations == len(full.policy_changes)
    assert full.iterations >= 3  # the chain needs the wait values to propagate back
    capped = lspi.lspi(basis, samples, ridge=0.0, max_iter=2)
    assert capped.iterations == 2 and not capped.converged and capped.delta > 0
    # the capped run's weights are the second iterate of the full run's sequence
    first = lstdq.lstdq(lstdq.Prepared.build(basis, samples), np.zeros(basis.dim), 0.0)
    second = lstdq.lstdq(lstdq.Prepared.build(basis, samples), first, 0.0)
    np.testing.assert_allclose(capped.weights, second, atol=1e-12)
    assert capped.delta == pytest.approx(np.linalg.norm(second - first))


# --- eqs. (1) and (2) against a per-sample loop -------------------------------------------------

def _random_samples(rng, N=30, n=2, L=400):
    table = rng.normal(size=(N, n))
    kind = np.where(rng.uniform(size=L) < 0.05, rng.choice([eps.S0, eps.S1], L), eps.CONTINUOUS).astype(np.int8)
    next_kind = rng.choice([eps.CONTINUOUS, eps.S0, eps.S1, eps.END], L, p=[0.5, 0.2, 0.2, 0.1]).astype(np.int8)
    next_kind[kind != eps.CONTINUOUS] = eps.END
    state = np.where(kind == eps.CONTINUOUS, rng.integers(N, size=L), -1)
    next_state = np.where(next_kind == eps.CONTINUOUS, rng.integers(N, size=L), -1)
    return eps.Samples(table, kind, state, rng.integers(4, size=L).astype(np.int8), rng.normal(size=L),
                       next_kind, next_state)


def _phi_ref(basis, kind, s, a):
    """phi(s, a) written out from rbf_basis.py's layout, one sample at a time."""
    phi = np.zeros(4 * basis.K + 2)
    if kind == eps.CONTINUOUS:
        u = (s - basis.offset) / basis.scale
        for k in range(basis.K):
            phi[a * basis.K + k] = np.exp(-np.sum((u - basis.centres[k]) ** 2) / (2 * basis.sigma ** 2))
    elif kind == eps.S0:
        phi[4 * basis.K] = 1.0
    elif kind == eps.S1:
        phi[4 * basis.K + 1] = 1.0
    return phi


def test_eqs_1_and_2_equal_a_loop_over_samples():
    rng = np.random.default_rng(0)
    smp = _random_samples(rng)
    basis = RbfBasis(np.array([0.1, -0.2]), np.array([1.3, 0.7]), rng.normal(size=(5, 2)), 0.9)
    w = rng.normal(size=basis.dim)
    A_ref, b_ref = np.zeros((basis.dim, basis.dim)), np.zeros(basis.dim)
    s, s_next = smp.s, smp.s_next
    for l in range(len(smp)):
        phi = _phi_ref(basis, smp.kind[l], s[l], smp.action[l])
        q_next = [_phi_ref(basis, smp.next_kind[l], s_next[l], a) @ w for a in range(4)]
        phi_next = _phi_ref(basis, smp.next_kind[l], s_next[l], int(np.argmax(q_next)))
        A_ref += np.outer(phi, phi - phi_next)
        b_ref += phi * smp.reward[l]
    A, b = lstdq.Prepared.build(basis, smp).normalised(w)
    np.testing.assert_allclose(A, A_ref / len(smp), atol=1e-13)
    np.testing.assert_allclose(b, b_ref / len(smp), atol=1e-13)


def test_samples_of_an_episode():
    out = np.array([[[1, -1], [-1, -1], [1, 1]], [[-1, 1], [1, -1], [-1, -1]]], np.int8)  # (T 2, 3, R 2)
    smp = eps.from_episodes([eps.Episode(np.array([[0.0], [1.0]]), out)])
    got = set(zip(smp.kind, smp.state, smp.action, smp.reward, smp.next_kind, smp.next_state))
    C, S0, S1, E = eps.CONTINUOUS, eps.S0, eps.S1, eps.END
    want = {(C, 0, 0, 0.0, C, 1), (C, 1, 0, 0.0, S0, -1), (S0, -1, 0, -1.0, E, -1), (S1, -1, 0, 1.0, E, -1)}
    moves = [(C, t, p + 1, 0.0, S1 if out[t, p, r] > 0 else S0, -1)
             for t in range(2) for p in range(3) for r in range(2)]
    assert len(smp) == 2 + 2 + len(moves) and got == want | set(moves)
    # every move sample is there with its multiplicity
    m = smp.action > 0
    assert (smp.next_kind[m] == S1).sum() == (out > 0).sum()


# --- Online LSTD-Q (Algorithm 2) ---------------------------------------------------------------

def _online_setup(K=12, seed=0):
    episodes = synthetic_episodes(40, T=12, R=3, seed=seed)
    smp = eps.from_episodes(episodes)
    b = RbfBasis.fit(smp.table, K, 1.0)
    basis = RbfBasis(b.offset, b.scale, b.centres, centre_spacing(b.centres))
    return basis, smp, lspi.lspi(basis, smp, ridge=1e-5)


def _new_samples(rng, smp, m):
    out = []
    for _ in range(m):
        s = smp.table[rng.integers(len(smp.table))] + 0.01 * rng.normal(size=smp.table.shape[1])
        a = int(rng.integers(4))
        if a == 0 and rng.uniform() < 0.8:
            out.append((s, 0, 0.0, smp.table[rng.integers(len(smp.table))], eps.CONTINUOUS))
        else:
            out.append((s, a, 0.0, None, int(rng.choice([eps.S0, eps.S1]))))
    return out


def test_online_updates_equal_batch_lstdq_with_the_same_policy():
    basis, smp, res = _online_setup()
    assert res.converged
    online = online_lstdq.OnlineLstdq.from_lspi(basis, smp, res, ridge=1e-5)
    w1 = online.weights.copy()  # the policy of every following a'
    for x in _new_samples(np.random.default_rng(1), smp, 300):
        online.add(*x)
    w = online.solve()
    grown = online.samples
    assert len(grown) == len(smp) + 300
    prep = lstdq.Prepared.build(basis, grown)
    # the initial D's a' were taken under the LSPI result's policy, which equals w1's (converged)
    np.testing.assert_array_equal(prep.next_policy(w1)[:len(lstdq.Prepared.build(basis, smp).pair_action)],
                                  lstdq.Prepared.build(basis, smp).next_policy(res.weights))
    batch = lstdq.lstdq(prep, w1, online.batch_ridge)
    np.testing.assert_allclose(w, batch, atol=1e-10)


def test_online_steps_keep_the_inverse_equal_to_a_direct_solve():
    basis, smp, res = _online_setup()
    online = online_lstdq.OnlineLstdq.from_lspi(basis, smp, res, ridge=1e-5, refresh_every=10_000)
    ref_A, ref_b, w_ref = online.A.copy(), online.b.copy(), online.weights.copy()
    P = online.rho * lstdq.ridge_diagonal(basis)
    for s, a, r, s_next, kind in _new_samples(np.random.default_rng(2), smp, 150):
        w = online.step(s, a, r, s_next, kind)
        # Algorithm 2 written out: a' greedy under the previous w, then a direct solve
        phi = basis.phi([eps.CONTINUOUS], basis.psi(s[None]), [a])[0]
        if kind == eps.CONTINUOUS:
            psi_n = basis.psi(s_next[None])
            a_n = int(np.argmax(basis.q(psi_n, w_ref)[0]))
            phi_n = basis.phi([kind], psi_n, [a_n])[0]
        else:
            phi_n = basis.phi([kind], np.zeros((1, basis.K)), [0])[0]
        ref_A += np.outer(phi, phi - phi_n)
        ref_b += phi * r
        w_ref = np.linalg.solve(ref_A + np.diag(P), ref_b)
        np.testing.assert_allclose(w, w_ref, atol=1e-9)
    assert online.check() < 1e-9


# --- policy evaluation and cross validation -----------------------------------------------------

def test_policy_evaluation_on_hand_made_outcomes():
    o = -np.ones((3, 3, 2), np.int8)
    o[1, 2] = [1, -1]  # backhand at step 1 succeeds in repetition 0
    o[2, 0] = [1, 1]
    ep = eps.Episode(np.zeros((3, 1)), o)
    got = policy_eval.first_move_success([ep, ep, ep], [np.array([0, 3, 1]), np.array([0, 0, 1]), np.zeros(3, int)])
    np.testing.assert_array_equal(got, [[1, 0], [1, 1], [0, 0]])
    np.testing.assert_array_equal(policy_eval.fixed_success([ep], 0, 2), [[1, 1]])
    np.testing.assert_array_equal(policy_eval.fixed_success([ep], 0, 5), [[0, 0]])  # window over: no move
    np.testing.assert_array_equal(policy_eval.choice_success([ep], [np.array([0, 2, 1])], 1), [[1, 0]])
    # w = 0: every action ties, the policy waits (lowest index) and fails
    basis = RbfBasis(np.zeros(1), np.ones(1), np.zeros((2, 1)), 1.0)
    np.testing.assert_array_equal(policy_eval.greedy_success(basis, np.zeros(basis.dim), [ep]), [[0, 0]])


def test_cross_validation_keeps_groups_together_and_picks_the_best_point():
    episodes = synthetic_episodes(90, T=20, R=3, seed=4)
    groups = np.arange(90) // 3
    fold = policy_cv.fold_of_groups(groups, 3, seed=0)
    assert all(len(set(fold[groups == g])) == 1 for g in np.unique(groups))
    grid = policy_cv.Grid(K=(10, 20), sigma_factor=(1.0,), ridge=(1e-7, 1e-3))
    cv = policy_cv.cross_validate(episodes, groups, grid, folds=3)
    scores = [p["success"] for p in cv["points"]]
    assert cv["best"]["success"] == max(scores) and len(scores) == 4
    assert all(p["success"] == pytest.approx(np.mean(p["per_fold"])) for p in cv["points"])
    # the learned policy beats every fixed pose at every step on this problem
    fixed = max(policy_eval.fixed_success(episodes, p, t).mean() for p in range(3) for t in range(20))
    assert cv["best"]["success"] > fixed + 0.1


# --- bad input ----------------------------------------------------------------------------------

def test_bad_input_is_refused_with_the_reason():
    good = eps.Episode(np.zeros((4, 2)), np.ones((4, 3, 2), np.int8))
    with pytest.raises(ValueError, match=r"episode 0: outcomes must be \(T, 3, R\)"):
        eps.from_episodes([eps.Episode(np.zeros((4, 2)), np.ones((4, 2, 2), np.int8))])
    with pytest.raises(ValueError, match=r"episode 1: states: a non-finite value at \[0, 0\]"):
        eps.from_episodes([good, eps.Episode(np.full((4, 2), np.nan), np.ones((4, 3, 2), np.int8))])
    with pytest.raises(ValueError, match=r"outcomes must be \+1 or -1"):
        eps.from_episodes([eps.Episode(np.zeros((4, 2)), np.zeros((4, 3, 2), np.int8))])
    with pytest.raises(ValueError, match="episode 1: states have 3 dimensions"):
        eps.from_episodes([good, eps.Episode(np.zeros((4, 3)), np.ones((4, 3, 2), np.int8))])
    smp = eps.from_episodes([good])
    basis = RbfBasis(np.zeros(2), np.ones(2), np.zeros((3, 2)), 1.0)
    with pytest.raises(ValueError, match="w0: a non-finite value"):
        lspi.lspi(basis, smp, w0=np.full(basis.dim, np.nan))
    with pytest.raises(ValueError, match="w0 has shape"):
        lspi.lspi(basis, smp, w0=np.zeros(5))
    with pytest.raises(ValueError, match="ridge lambda must be"):
        lspi.lspi(basis, smp, ridge=-1.0)
    with pytest.raises(ValueError, match="max_iter"):
        lspi.lspi(basis, smp, max_iter=0)
    with pytest.raises(ValueError, match="samples have 2-dimensional states, the basis 3"):
        lspi.lspi(RbfBasis(np.zeros(3), np.ones(3), np.zeros((3, 3)), 1.0), smp)
    with pytest.raises(ValueError, match="sigma_s must be"):
        lspi.lspi(RbfBasis(np.zeros(2), np.ones(2), np.zeros((3, 2)), 0.0), smp)
    with pytest.raises(ValueError, match=r"w: a non-finite value at \[0\]"):
        policy_eval.greedy_success(basis, np.r_[np.nan, np.zeros(basis.dim - 1)], [good])
    bad = eps.Samples(smp.table, smp.kind, smp.state, smp.action + 4, smp.reward, smp.next_kind, smp.next_state)
    with pytest.raises(ValueError, match="action must be in 0..3"):
        lspi.lspi(basis, bad)
    with pytest.raises(ValueError, match="K = 9 centres, but the training states have 1 distinct rows"):
        RbfBasis.fit(smp.table, 9, 1.0)
    online = online_lstdq.OnlineLstdq(basis, smp, np.zeros(basis.dim))
    with pytest.raises(ValueError, match="a continuous next state must have shape"):
        online.add(np.zeros(2), 0, 0.0, None)
    with pytest.raises(ValueError, match="action 7"):
        online.add(np.zeros(2), 7, 0.0, None, eps.S0)
