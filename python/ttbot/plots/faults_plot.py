"""``ttbot eval faults --plot PNG``: per fault of the world's cameras, the launcher return rate
(forehand serves, forehand pose) and the rally return rate against player A, each with its 95 %
Wilson interval, the clean world first; the goals drawn where the issue sets them."""

from __future__ import annotations

import numpy as np

from ttbot.plots import new_figure, save


def draw(result: dict, path) -> None:
    names = list(result["faults"])
    if not names:
        raise ValueError("no fault has figures")
    fig = new_figure(12, 4.5)
    ax = fig.subplots()
    x = np.arange(len(names))
    for i, (key, label) in enumerate((("launcher", "launcher, forehand"), ("rally", "rallies vs A"))):
        rate = np.array([100 * result["faults"][n][key]["rate"] for n in names])
        lo = np.array([100 * result["faults"][n][key]["lo"] for n in names])
        hi = np.array([100 * result["faults"][n][key]["hi"] for n in names])
        ax.bar(x + (i - 0.5) * 0.38, rate, 0.38, yerr=[rate - lo, hi - rate], capsize=3, color=f"C{i}", label=label)
    if "two_ball_cameras_dead" in names:
        j = names.index("two_ball_cameras_dead")
        ax.hlines(85, j - 0.45, j + 0.05, colors="k", linestyles="--", label="goal: launcher >= 85 %")
    for n in ("false_blobs",):
        if n in names and "clean" in names:
            j, c = names.index(n), 100 * result["faults"]["clean"]["launcher"]["rate"]
            ax.fill_between([j - 0.45, j + 0.05], c - 3, c + 3, color="k", alpha=0.15, label="goal: clean +- 3 points")
    for n in names:
        err = result["faults"][n].get("racket_normal_error_deg_median")
        if err is not None:
            ax.text(names.index(n), 3, f"racket normal\n{err:.2f} deg", ha="center", fontsize=7, color="white")
    ax.set_xticks(x, [n.replace("_", "\n") for n in names], fontsize=8)
    ax.set_ylim(0, 105)
    ax.set_ylabel("returned [%] (95 % Wilson interval)")
    ax.set_title(f"faults of the world: {result['serves']} serves, {result['rally_seconds']:g} s of rallies per fault, "
                 f"ball cameras {result['ball_source']}, seed {result['seed']}", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    save(fig, path)
