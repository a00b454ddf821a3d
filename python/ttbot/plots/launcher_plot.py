"""``ttbot eval launcher --plot PNG``: with ``--matrix`` the anticipation paper's Fig. 6 as a heat map
(preparation pose x launcher region, success % and its 95 % Wilson interval in each cell); of one
run, its hit, over-the-net and return rates with their intervals."""

from __future__ import annotations

import math

import numpy as np

from ttbot.plots import new_figure, save, wilson95

CMAP = "viridis"  # perceptually ordered: a higher success is a brighter cell


def is_matrix(result: dict) -> bool:
    return "success_rate" not in result


def _react(v) -> str:
    return "the config's reaction time" if v is None or (isinstance(v, float) and math.isnan(v)) else f"react at {v:.2f} s"


def matrix_values(result: dict):
    """(poses, regions, success [%] (poses x regions), returned, serves) of a --matrix result."""
    poses = list(result)
    regions = list(result[poses[0]])
    returned = np.array([[result[p][r]["returned"] for r in regions] for p in poses], float)
    serves = np.array([[result[p][r]["serves"] for r in regions] for p in poses], float)
    success = np.array([[100 * result[p][r]["success_rate"] for r in regions] for p in poses], float)
    return poses, regions, success, returned, serves


def draw_matrix(result: dict, path) -> None:
    poses, regions, success, returned, serves = matrix_values(result)
    lo, hi = wilson95(returned, serves)
    fig = new_figure(1.6 * len(regions) + 2.6, 1.0 * len(poses) + 1.6)
    ax = fig.add_subplot()
    im = ax.imshow(success, cmap=CMAP, vmin=0, vmax=100, aspect="auto")
    cmap = im.get_cmap()
    for i in range(len(poses)):
        for j in range(len(regions)):
            r, g, b, _ = cmap(success[i, j] / 100)
            ink = "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"
            ax.text(j, i, f"{success[i, j]:.0f} %\n[{100 * lo[i, j]:.0f}, {100 * hi[i, j]:.0f}]",
                    ha="center", va="center", color=ink, fontsize=9)
    ax.set_xticks(range(len(regions)), regions)
    ax.set_yticks(range(len(poses)), poses)
    ax.set_xlabel("launcher region")
    ax.set_ylabel("preparation pose")
    first = result[poses[0]][regions[0]]
    n = f"n = {int(serves.flat[0])} serves per cell" if (serves == serves.flat[0]).all() else \
        f"n = {int(serves.min())}-{int(serves.max())} serves per cell"
    ax.set_title(f"Fig. 6: returned [%] with 95 % Wilson interval\n{n}, seed {first['seed']}, "
                 f"{_react(first['react_at'])}", fontsize=10)
    fig.colorbar(im, ax=ax, label="returned [%]")
    fig.tight_layout()
    save(fig, path)


def draw_single(result: dict, path) -> None:
    n = result["serves"]
    names = ("hit", "over the net", "returned")
    k = np.array([result["hit"], result["over_net"], result["returned"]], float)
    lo, hi = wilson95(k, n)
    rate = 100 * k / max(n, 1)
    fig = new_figure(6.4, 3.2)
    ax = fig.add_subplot()
    y = np.arange(len(names))
    ax.barh(y, rate, xerr=[rate - 100 * lo, 100 * hi - rate], capsize=4, color=["C0", "C1", "C2"])
    for yi, v, kk in zip(y, rate, k):
        ax.text(2, yi, f"{v:.1f} % ({int(kk)}/{n})", va="center", color="white", fontsize=9)
    ax.set_yticks(y, names)
    ax.invert_yaxis()  # read top-down: hit, then over the net, then returned
    ax.set_xlim(0, 100)
    ax.set_xlabel("share of the serves [%] (95 % Wilson interval)")
    ax.set_title(f"launcher {result['region']}, pose {result['pose']}: n = {n} serves, seed {result['seed']}, "
                 f"{_react(result['react_at'])}\nmean reward {result['mean_reward']:.3f}, landing error "
                 f"{100 * result['landing_error_mean_m']:.1f} cm, refused {result['refused']}", fontsize=9)
    fig.tight_layout()
    save(fig, path)


def draw(result: dict, path) -> None:
    (draw_matrix if is_matrix(result) else draw_single)(result, path)
