"""The shortest feasible hitting movement (ttbot.striking.hit_duration) against the quintic's
closed form: rest to rest over Δq in T peaks at |q̇| = 15/8 Δq/T and |q̈| = 10/√3 Δq/T², so the
shortest T is the larger of 15/8 Δq/v_max and sqrt(10/√3 Δq/a_max)."""

import numpy as np
import pytest

from ttbot.striking import hit_duration as hd


@pytest.mark.parametrize("dq, vmax, amax", [(1.0, 10.0, 200.0), (0.5, 2.0, 200.0), (2.0, 10.0, 20.0)])
def test_rest_to_rest_matches_the_closed_form(dq, vmax, amax):
    q0 = np.zeros(7)
    q1 = np.zeros(7)
    q1[3] = dq
    ok = hd.feasible_within(q0, q1, np.zeros(7), np.full(7, vmax), np.full(7, amax))
    want = max(15 / 8 * dq / vmax, np.sqrt(10 / np.sqrt(3) * dq / amax))
    got = hd.shortest_duration(ok, tol=1e-7)
    assert got == pytest.approx(want, rel=1e-5)


def test_a_final_velocity_against_the_move_needs_longer_and_an_unreachable_state_gives_none():
    q0, q1 = np.zeros(7), np.full(7, 0.3)
    lim_v, lim_a = np.full(7, 10.0), np.full(7, 200.0)
    still = hd.shortest_duration(hd.feasible_within(q0, q1, np.zeros(7), lim_v, lim_a))
    back = hd.shortest_duration(hd.feasible_within(q0, q1, np.full(7, -3.0), lim_v, lim_a))  # must turn round
    assert back > 1.2 * still
    # A final velocity above the limit is infeasible at any duration.
    assert hd.shortest_duration(hd.feasible_within(q0, q1, np.full(7, 11.0), lim_v, lim_a)) is None
