"""A striking run's trials as ttbot-rt's own log has them: what makes a datagram the learner lost
cost a segment instead of the run's results (learning.py).

The learner hears plans and results over UDP multicast, and a socket drops datagrams when its
reader is not scheduled for a few tenths of a second (ttbot-rt on the fast clock sends ~5 MB/s on
every channel to the one group; the 4 MB receive buffer holds well under a second of it). A lost
replan makes the learner join the result with an earlier plan of the same striking time: another
striking point than the one the reward was centred on, silently. ttbot-rt's log of the same run is
complete: its publisher logs every message it sends, from the same queue, and on the fast clock
nothing is dropped there (wire/publisher.h). So after each segment the saved trials are held
against the log's (:func:`logged_trials`: the learner's join and Sec. II-B over every plan and
result of the log, in order), and the first that differs (:func:`first_unheard`) is where the
learner's view of the run broke.
"""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from ttbot.striking import learner as lrn
from ttbot.striking.database import Database


def logged_trials(log: Path, empty: Database, strict: bool = True) -> List[lrn.Trial]:
    """The trials of ttbot-rt's log `log`, one per TT_STROKE_RESULT, the database updated from
    `empty` (its U_N, Sigma_h, gamma) as the learner does. strict=False: a log cut short (a
    ttbot-rt stopped early) gives the trials of its complete events."""
    from ttbot import msgs
    from ttbot.logs import iter_events

    db = Database(empty.capacity, empty.sigma_h_inv2.copy(), empty.gamma)
    plans: Dict[int, list] = {}
    trials = []
    for _, e in iter_events(log, strict=strict):
        if e.channel == "TT_STRIKE_PLAN":
            p = msgs.strike_plan_t.decode(e.data)
            plans.setdefault(int(p.flight_id), []).append(p)
        elif e.channel == "TT_STROKE_RESULT":
            r = msgs.stroke_result_t.decode(e.data)
            plan, why = lrn.join(plans.pop(int(r.flight_id), None), r)
            trials.append(lrn.trial_of(plan, why, r, db))
    return trials


def first_unheard(saved: Sequence[lrn.Trial], logged: Sequence[lrn.Trial]) -> Optional[Tuple[int, str]]:
    """(index, field) of the first saved trial that differs from the log's, or None when every
    saved trial is the log's ("missing": the log ends before it)."""
    for j, t in enumerate(saved):
        if j >= len(logged):
            return j, "missing"
        name = lrn.first_difference(t, logged[j])
        if name is not None:
            return j, name
    return None
