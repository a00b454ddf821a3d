"""Resident memory of a process over time, and its trend after a warm-up.

RSS is read from ``/proc/PID/status`` (VmRSS). ttbot-rt locks its memory (``mlockall``,
MCL_CURRENT | MCL_FUTURE, when permitted), so every page it allocates is resident at once and
RSS follows its allocations without the kernel's paging in between.

The trend is the least-squares slope of RSS against time over the samples after the warm-up,
with its standard error from the residuals (``sigma^2 / sum (t - mean t)^2``). RSS moves in steps
(allocator arenas, page-sized growth), so residuals are correlated and that error is a lower bound
on the real uncertainty; the rise after the warm-up (last minus first sample) is reported too.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple


def rss_kb(pid: int) -> Optional[int]:
    """VmRSS of `pid` [kB], None once the process has gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError):
        return None
    return None


def slope(t_s: Sequence[float], y: Sequence[float]) -> Tuple[float, float]:
    """Least-squares slope of y against t [y units per second] and its standard error; (nan, nan)
    with fewer than 3 samples or no spread in t."""
    n = len(t_s)
    if n < 3:
        return math.nan, math.nan
    tm, ym = sum(t_s) / n, sum(y) / n
    stt = sum((t - tm) ** 2 for t in t_s)
    if stt <= 0:
        return math.nan, math.nan
    b = sum((t - tm) * (v - ym) for t, v in zip(t_s, y)) / stt
    a = ym - b * tm
    rss = sum((v - a - b * t) ** 2 for t, v in zip(t_s, y))
    return b, math.sqrt(rss / (n - 2) / stt)


def trend(samples: Sequence[Tuple[float, float]], warmup_s: float) -> dict:
    """samples: (wall time since start [s], RSS [MB]). Figures after `warmup_s`: slope and its
    standard error [MB/h], first, last and max RSS [MB], growth (last - first) [MB]."""
    after = [(t, v) for t, v in samples if t >= warmup_s]
    b, se = slope([t for t, _ in after], [v for _, v in after])
    return {
        "warmup_s": warmup_s,
        "samples_after_warmup": len(after),
        "slope_mb_per_h": b * 3600.0,
        "slope_se_mb_per_h": se * 3600.0,
        "rss_first_mb": samples[0][1] if samples else math.nan,
        "rss_after_warmup_mb": after[0][1] if after else math.nan,
        "rss_last_mb": samples[-1][1] if samples else math.nan,
        "rss_max_mb": max(v for _, v in samples) if samples else math.nan,
        "growth_after_warmup_mb": after[-1][1] - after[0][1] if after else math.nan,
        "max_above_warmup_mb": max(v for _, v in after) - after[0][1] if after else math.nan,
    }
