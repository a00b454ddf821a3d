"""``ttbot dataset cues --plot PNG``: the cue curve — the ridge reference's mean |X error| and |Z error|
on the test strokes against time before the opponent's hit, with the error of not anticipating at
all (the middle pose, X = 0) and the start of the forward swing marked."""

from __future__ import annotations

import numpy as np

from ttbot.plots import new_figure, save

FORWARD_SWING_S = 0.16  # what `ttbot dataset cues` marks as the forward swing's start


def _span(values) -> str:
    v = sorted(set(values))
    return f"{v[0]}" if len(v) == 1 else f"{v[0]}-{v[-1]}"


def draw(result: list, path) -> None:
    rows = sorted(result, key=lambda r: -r["t_before_hit_s"])
    t = np.array([r["t_before_hit_s"] for r in rows])
    fig = new_figure(6.4, 4.2)
    ax = fig.add_subplot()
    ax.plot(t, [100 * r["x_error_mean_m"] for r in rows], "o-", ms=4, label="ridge reference, X")
    ax.plot(t, [100 * r["z_error_mean_m"] for r in rows], "s--", ms=3, label="ridge reference, Z")
    ax.plot(t, [100 * r["middle_pose_x_distance_m"] for r in rows], ":", color="grey",
            label="middle pose (X = 0): no anticipation")
    if t.min() <= FORWARD_SWING_S <= t.max():
        ax.axvline(FORWARD_SWING_S, color="C3", lw=0.8, ls="-.", label="forward swing starts")
    ax.set_xlim(t.max(), t.min())  # time runs towards the hit, left to right
    ax.set_ylim(bottom=0)
    ax.set_xlabel("time before the opponent's hit [s]")
    ax.set_ylabel("mean |error| on the hitting plane [cm]")
    ax.set_title(f"cue curve: {_span(r['test'] for r in rows)} test strokes per time, ridge trained on "
                 f"{_span(r['train'] for r in rows)} knowledge-base strokes", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)
