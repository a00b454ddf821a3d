"""The striking-point database (python/ttbot/striking/database.py and ttbot-rt's
prediction/striking_database.h) against a direct transcription of eqs. (3)-(9)."""

from __future__ import annotations

import numpy as np
import pytest

from ttbot.striking.database import Database


def _direct_estimate(P, R, q, s, gamma, U):
    """Eqs. (3)-(6), one query at a time, with loops."""
    out = []
    for x in q:
        f = [np.exp(-0.5 * sum(s[k] * (x[k] - p[k]) ** 2 for k in range(3))) for p in P]
        num, den = sum(fi * r for fi, r in zip(f, R)), sum(f)
        c = max(f) if f else 0.0
        out.append((num / den if den > 0 else 1.0, c, gamma * (1 - len(P) / U) ** 2 * (1 - c) ** 2))
    return np.array(out)


def _random(n, rng):
    P = np.c_[rng.uniform(-1.9, -1.3, n), rng.uniform(-0.8, 0.8, n), rng.uniform(0.8, 1.3, n)]
    return P, rng.uniform(-0.5, 1.0, n)


@pytest.mark.parametrize("n", [0, 1, 13, 100])
def test_estimate_equals_the_transcription_and_ttbot_rts(n):
    from ttbot import _core

    rng = np.random.default_rng(n)
    s, gamma = np.array([60.0, 120.0, 200.0]), 0.4
    P, R = _random(n, rng)
    db = Database(100, s, gamma, P, R)
    q, _ = _random(300, rng)
    want = _direct_estimate(P, R, q, s, gamma, 100)
    got = np.c_[db.estimate(q)]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    cpp = _core.StrikingDatabase(100, s, gamma)
    cpp.set(P, R)
    cpp_mu, cpp_c, cpp_var = cpp.evaluate(q)
    # ttbot-rt sums mu's kernel ratios in single precision (prediction/kernel_ratio_sums.h): within
    # 2e-6 of the rewards' spread about their mean; c and sigma^2 are double.
    spread = np.abs(R - R.mean()).max() if n else 0.0
    np.testing.assert_allclose(cpp_mu, want[:, 0], rtol=0, atol=2e-6 * spread + 1e-15)
    np.testing.assert_allclose(np.c_[cpp_c, cpp_var], want[:, 1:], rtol=0, atol=1e-12)


def _direct_update(P, R, p, r, s, U):
    """Sec. II-B, written out."""
    P, R = [list(x) for x in P], list(R)
    f = lambda a, b: np.exp(-0.5 * sum(s[k] * (a[k] - b[k]) ** 2 for k in range(3)))
    if len(P) < U:
        return P + [list(p)], R + [r], "appended"
    to_new = [f(x, p) for x in P]
    i = max(range(len(P)), key=lambda k: (to_new[k], -k))  # eq. (8), the first on ties
    lhs = sum(f(x, P[i]) for x in P) - f(P[i], P[i])
    rhs = sum(to_new) - to_new[i]
    if lhs >= rhs:
        P[i], R[i] = list(p), r
        return P, R, f"replaced {i}"
    return P, R, "not stored"


def test_update_follows_sec_2b_on_random_streams():
    rng = np.random.default_rng(7)
    s = np.array([100.0, 100.0, 100.0])
    db = Database(20, s, 0.25)
    P, R = np.zeros((0, 3)), np.zeros(0)
    seen = set()
    for _ in range(300):
        (p,), (r,) = _random(1, rng)
        what = db.update(p, r)
        P, R, want = _direct_update(P, R, p, r, s, 20)
        assert what == want
        np.testing.assert_array_equal(db.positions, np.asarray(P).reshape(-1, 3))
        np.testing.assert_array_equal(db.rewards, R)
        seen.add("replaced" if what.startswith("replaced") else what)
    assert seen == {"appended", "replaced", "not stored"} and db.N == 20


def test_a_crowded_entry_is_replaced_and_a_lonely_one_kept():
    s = np.array([100.0, 100.0, 100.0])
    base = np.array([[0, 0, 0], [0.01, 0, 0], [1, 0, 0]], float)
    db = Database(3, s, 0.25, base, [0.1, 0.2, 0.3])
    # Near the crowded pair: its nearest entry (index 1) is crowded by index 0: replaced.
    assert db.update([0.02, 0, 0], 0.9) == "replaced 1"
    # Entries at x = 0, 0.3, 1; p* at 0.05, nearest the entry at 0, which the others crowd less
    # (f(0.3, 0) = e^-4.5) than they would crowd p* (f(0.3, 0.05) = e^-3.125): not stored.
    db2 = Database(3, s, 0.25, np.array([[0, 0, 0], [0.3, 0, 0], [1, 0, 0]], float), [0.1, 0.2, 0.3])
    assert db2.update([0.05, 0, 0], 0.5) == "not stored"


def test_bad_databases_are_refused_with_the_reason():
    from ttbot import _core

    with pytest.raises(ValueError, match="more than U_N"):
        Database(2, positions=np.zeros((3, 3)), rewards=np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        Database(5, positions=[[np.nan, 0, 0]], rewards=[0.0])
    cpp = _core.StrikingDatabase(2)
    cpp.set(np.zeros((1, 3)), np.array([0.5]))
    with pytest.raises(ValueError, match="3 entries, more than U_N = 2"):
        cpp.set(np.zeros((3, 3)), np.zeros(3))
    with pytest.raises(ValueError, match="not finite"):
        cpp.set(np.array([[0.0, np.inf, 0.0]]), np.array([0.0]))
    assert cpp.size == 1  # the old one stays
    with pytest.raises(ValueError, match="gamma"):
        _core.StrikingDatabase(10, np.ones(3), -0.1)  # 0 is allowed: no exploration (the ablation)
