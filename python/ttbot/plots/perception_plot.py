"""``ttbot eval perception --plot PNG``: the perception error curves against the simulator's truth —
the ball's 3-D error distribution (four cameras and one dead) and its RMS along the table, the
filter's velocity error against the time into a flight segment, the predicted hitting point's error
against the time to the hit, and the opponent racket's centre and normal errors (cumulative).
A panel whose curve the JSON does not hold (one written before the curves were added) says so."""

from __future__ import annotations

import numpy as np

from ttbot.plots import new_figure, save


def _goal(key: str):
    from ttbot.perception_eval import GOALS

    return next((g for k, _, g in GOALS if k == key), None)


def _missing(ax, key: str) -> None:
    ax.text(0.5, 0.5, f"no {key} in this JSON\n(re-run ttbot eval perception)", ha="center", va="center",
            transform=ax.transAxes, color="grey")


def _cdf(ax, h: dict, label: str, goal=None, median=None, unit=""):
    """The share of the values at or below each upper edge; values beyond the last edge keep it below 1."""
    e = np.asarray(h["edges"], float)
    c = np.asarray(h["counts"], float)
    total = c.sum() + h.get("over", 0)
    if total == 0:
        return _missing(ax, label)
    share = np.r_[0.0, np.cumsum(c)] / total
    ax.step(e, 100 * share, where="post", label=f"{label} ({int(total)} frames)")
    # up to where the curve reaches 99.5 % (or the goal): the histogram's range is much wider
    right = e[min(np.searchsorted(share, 0.995), len(e) - 1)]
    ax.set_xlim(0, 1.15 * max(right, goal or 0.0))
    if median is not None and median == median:
        ax.axvline(median, color="C0", ls="--", lw=0.8, label=f"median {median:.2f} {unit}")
    if goal is not None:
        ax.axvline(goal, color="C3", ls=":", label=f"goal: median <= {goal:g} {unit}")
    ax.set_ylim(0, 100)
    ax.set_ylabel("share of the frames at or below [%]")
    ax.legend(fontsize=7, loc="lower right")


def _ball_histogram(ax, r: dict) -> None:
    if "ball_error_hist_mm" not in r:
        return _missing(ax, "ball_error_hist_mm")
    top = 0.0
    for key, rms_key, label in (("ball_error_hist_mm", "ball_rms_mm", "4 cameras"),
                                ("ball_error_hist_mm_one_camera_dead", "ball_rms_mm_one_camera_dead", "one camera dead")):
        if key not in r:
            continue
        e, c, over = np.asarray(r[key]["edges"], float), np.asarray(r[key]["counts"], float), r[key].get("over", 0)
        if c.sum() == 0:
            continue
        ax.stairs(100 * c / (c.sum() + over) / np.diff(e), e, label=f"{label}: RMS {r[rms_key]:.2f} mm")
        top = max(top, e[1 + np.searchsorted(np.cumsum(c) / c.sum(), 0.995)])  # hide the long, empty tail
    ax.set_xlim(0, top or None)
    ax.set_xlabel("3-D error of a true point [mm]")
    ax.set_ylabel("density [% per mm]")
    ax.set_title(f"ball: triangulated points ({r['points']} points, {r['serves']} serves)", fontsize=9)
    ax.legend(fontsize=7)


def _ball_by_x(ax, r: dict) -> None:
    rows = r.get("ball_error_by_x")
    if not rows:
        return _missing(ax, "ball_error_by_x")
    ax.plot([b["x_m"] for b in rows], [b["rms_mm"] for b in rows], "o-", ms=3)
    goal = _goal("ball_rms_mm")
    if goal is not None:
        ax.axhline(goal, color="C3", ls=":", label=f"goal: RMS <= {goal:g} mm (play volume)")
    ax.set_xlabel("ball x along the table [m] (robot at x < 0)")
    ax.set_ylabel("RMS 3-D error [mm]")
    ax.set_ylim(bottom=0)
    ax.set_title("ball: RMS error along the table (4 cameras)", fontsize=9)
    ax.legend(fontsize=7)


def _filter(ax, r: dict) -> None:
    rows = r.get("velocity_error_curve")
    if not rows:
        return _missing(ax, "velocity_error_curve")
    ax.semilogy([b["age_s"] for b in rows], [max(b["rms_mps"], 1e-4) for b in rows], "o-", ms=2)
    ax.axvline(0.05, color="grey", ls="--", lw=0.8, label="50 ms: where the figure starts")
    goal = _goal("velocity_rms_mps_after_50ms")
    if goal is not None:
        ax.axhline(goal, color="C3", ls=":", label=f"goal <= {goal:g} m/s after 50 ms; measured "
                                                   f"{r['velocity_rms_mps_after_50ms']:.3f}")
    ax.set_xlabel("time into the flight segment (serve, contact, bounce) [s]")
    ax.set_ylabel("RMS velocity error [m/s]")
    ax.set_title("filter: velocity error", fontsize=9)
    ax.legend(fontsize=7)


def _hit_point(ax, r: dict) -> None:
    rows = r.get("hit_point_curve")
    if not rows:
        return _missing(ax, "hit_point_curve")
    t = [1e3 * b["time_to_hit_s"] for b in rows]
    ax.semilogy(t, [max(b["error_cm"], 1e-3) for b in rows], "o-", ms=3)
    goal = _goal("hit_point_error_cm_at_150ms")
    if goal is not None:
        ax.plot([150], [goal], "v", color="C3", label=f"goal at 150 ms: <= {goal:g} cm")
    ax.set_xlim(max(t), 0)
    ax.set_xlabel("time to the hit [ms]")
    ax.set_ylabel("mean predicted hitting-point error [cm]")
    ax.set_title("prediction: hitting point on the virtual plane", fontsize=9)
    ax.legend(fontsize=7)


def _racket(ax, r: dict, key: str, median_key: str, goal_key: str, unit: str, title: str) -> None:
    if key not in r:
        return _missing(ax, key)
    _cdf(ax, r[key], "racket", _goal(goal_key), r.get(median_key), unit)
    ax.set_xlabel(f"error [{unit}]")
    ax.set_title(f"{title} ({r.get('racket_source')})", fontsize=9)


def draw(result: dict, path) -> None:
    fig = new_figure(15, 8.4)
    axes = fig.subplots(2, 3)
    _ball_histogram(axes[0, 0], result)
    _ball_by_x(axes[0, 1], result)
    _filter(axes[0, 2], result)
    _hit_point(axes[1, 0], result)
    _racket(axes[1, 1], result, "racket_center_error_hist_cm", "racket_center_error_cm_median",
            "racket_center_error_cm_median", "cm", "racket centre")
    _racket(axes[1, 2], result, "racket_normal_error_hist_deg", "racket_normal_error_deg_median",
            "racket_normal_error_deg_median", "deg", "racket normal")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.suptitle(f"perception against the truth: {result['serves']} launcher serves (seed {result['seed']}), "
                 f"ball cameras {result['ball_source']}; launcher return rate {100 * result['return_rate_perception']:.0f} % "
                 f"with perception, {100 * result['return_rate_truth_plus_noise']:.0f} % truth + noise", fontsize=10)
    fig.tight_layout()
    save(fig, path)
