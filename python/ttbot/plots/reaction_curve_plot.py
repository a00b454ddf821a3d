"""``ttbot eval reaction-curve --plot PNG``: the anticipation paper's Fig. 8 on the launcher — the
return rate against the time after the serve at which the arm starts its move to the correct
(oracle) pose, with the 95 % Wilson band."""

from __future__ import annotations

import numpy as np

from ttbot.plots import new_figure, save, wilson95


def draw(result: list, path) -> None:
    rows = sorted(result, key=lambda r: r["react_at"])
    t = np.array([r["react_at"] for r in rows], float)
    n = np.array([r["serves"] for r in rows], float)
    k = np.array([r["returned"] for r in rows], float)
    lo, hi = wilson95(k, n)
    fig = new_figure(6.4, 4.2)
    ax = fig.add_subplot()
    ax.fill_between(t, 100 * lo, 100 * hi, color="C0", alpha=0.2, label="95 % Wilson interval")
    ax.plot(t, 100 * k / n, "o-", color="C0", ms=4, label="returned")
    ax.plot(t, [100 * r["hit_rate"] for r in rows], "s:", color="C1", ms=3, label="hit")
    ax.set_xlabel("start of the move to the correct pose, after the serve [s]")
    ax.set_ylabel("share of the serves [%]")
    ax.set_ylim(0, 100)
    n_text = f"n = {int(n[0])} serves per point" if (n == n[0]).all() else f"n = {int(n.min())}-{int(n.max())} serves per point"
    ax.set_title(f"Fig. 8: success against reaction time\nlauncher {rows[0]['region']}, {n_text}, "
                 f"seed {rows[0]['seed']}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left")
    fig.tight_layout()
    save(fig, path)
