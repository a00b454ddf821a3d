"""``ttbot soak --plot PNG``: ttbot-rt's resident memory against wall time, the warm-up shaded,
the least-squares trend after it drawn over the samples; simulated time on the top axis."""

from __future__ import annotations

import numpy as np

from ttbot.plots import new_figure, save


def draw(result: dict, path) -> None:
    m = result["memory"]
    s = np.asarray(m["samples"], float).reshape(-1, 3)
    if len(s) == 0:
        raise ValueError("the soak has no memory samples")
    t, sim, rss = s[:, 0] / 60.0, s[:, 1], s[:, 2]
    fig = new_figure(9, 4.2)
    ax = fig.subplots()
    ax.plot(t, rss, ".", ms=2, color="C0", label="VmRSS of ttbot-rt")
    w = m["warmup_s"] / 60.0
    ax.axvspan(0, w, color="0.9", label=f"warm-up ({m['warmup_s']:.0f} s)")
    after = s[:, 0] >= m["warmup_s"]
    if after.sum() >= 3 and np.isfinite(m["slope_mb_per_h"]):
        ta = s[after, 0]
        fit = np.polyfit(ta, rss[after], 1)
        ax.plot(ta / 60.0, np.polyval(fit, ta), "-", color="C3",
                label=f"trend {m['slope_mb_per_h']:+.3f} ± {m['slope_se_mb_per_h']:.2g} MB/h")
    lo = rss[after].min() if after.any() else rss.min()
    hi = rss.max()
    ax.set_ylim(lo - 0.05 * max(hi - lo, 1.0), hi + 0.05 * max(hi - lo, 1.0))
    ax.set_xlabel("wall time [min]")
    ax.set_ylabel("resident memory [MB]")
    ax.set_title(f"soak: {result['wall_time_s'] / 60:.0f} min wall, {result['sim_time_s'] / 60:.0f} min simulated "
                 f"(y axis from the samples after the warm-up)", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    if len(t) > 1 and t[-1] > t[0]:
        top = ax.secondary_xaxis("top", functions=(lambda x: np.interp(x, t, sim / 60.0),
                                                   lambda x: np.interp(x, sim / 60.0, t)))
        top.set_xlabel("simulated time [min]")
    fig.tight_layout()
    save(fig, path)
