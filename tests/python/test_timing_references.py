"""Fig. 7's references that are not told the time to the hit (anticipation/timing_references.py),
on data built so that the answer is known: the hitting point is a time-dependent linear map of one
input, so one ridge per true time fits it exactly and one pooled ridge cannot."""

import numpy as np
import pytest

from ttbot.anticipation import timing_references as tr

TIMES = (0.3, 0.2, 0.1, 0.0)


def _data(time_observable: bool, n: int = 400, seed: int = 3):
    rng = np.random.default_rng(seed)
    f1 = rng.normal(size=n)
    Y = np.stack([f1, 0.5 * f1], axis=1)  # per stroke; the instant changes the inputs, not the target
    per_time = []
    for t in TIMES:
        F = rng.normal(size=(n, 16))
        F[:, 1] = f1 / (1.0 + 10.0 * t)  # the stroke reveals its target more clearly as the hit nears
        F[:, 0] = t if time_observable else rng.normal(size=n)
        if time_observable:
            F[:, 15] = np.nan if t == 0.3 else 0.3 - t  # time since the swing; none seen yet at 0.3 s
        else:
            F[:, 15] = rng.normal(size=n)
        per_time.append(F)
    return per_time, Y


def _errors(time_observable: bool):
    per_time, Y = _data(time_observable)
    train, test = np.arange(0, 300), np.arange(300, 400)
    refs = tr.fit(per_time, Y, TIMES, train)
    true_t, est_t, pooled, tau_err = [], [], [], []
    for i, t in enumerate(TIMES):
        F = per_time[i][test]
        est, pool, tau = refs.predict(F)
        true_t.append(np.abs(refs.per_time[i](F[:, :15]) - Y[test]).mean())
        est_t.append(np.abs(est - Y[test]).mean())
        pooled.append(np.abs(pool - Y[test]).mean())
        tau_err.append(np.abs(tau - t).max())
    return np.array(true_t), np.array(est_t), np.array(pooled), np.array(tau_err)


def test_an_observable_time_gives_the_per_time_reference_and_beats_the_pooled_ridge():
    true_t, est_t, pooled, tau_err = _errors(time_observable=True)
    assert tau_err.max() < 0.05  # the nearest of TIMES (0.1 apart) is the true one
    assert np.allclose(est_t, true_t, rtol=0, atol=1e-12)
    assert true_t.max() < 0.02  # each time's map is linear: the per-time ridge fits it
    assert pooled.mean() > 5 * true_t.mean()


def test_an_unobservable_time_costs_the_reference_its_edge():
    true_t, est_t, pooled, _ = _errors(time_observable=False)
    assert true_t.max() < 0.02
    assert est_t.mean() > 3 * true_t.mean()


def test_instants_before_a_swing_use_zero_for_the_time_since_it():
    per_time, Y = _data(True)
    refs = tr.fit(per_time, Y, TIMES, np.arange(300))
    F = per_time[0][300:310].copy()
    a = refs.predict(F)
    F[:, 15] = 0.0
    b = refs.predict(F)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
