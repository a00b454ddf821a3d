"""``ttbot rallies --plot PNG``: per simulated player, the robot's return rate (robot returns /
opponent strokes that met the ball, the figure README reports) with its 95 % Wilson interval, the
rally-length distribution, and where the opponent's balls truly reached the robot's regions."""

from __future__ import annotations

import numpy as np

from ttbot.plots import new_figure, save, wilson95

REGIONS = ("forehand", "middle", "backhand")


def return_rates(result: dict):
    """(players, returns, opponent strokes) of the players with figures."""
    players = [p for p, f in result.items() if f]
    returns = np.array([result[p]["robot_returns"] for p in players], float)
    strokes = np.array([result[p]["opponent_strokes"] for p in players], float)
    return players, returns, strokes


def draw(result: dict, path) -> None:
    players, k, n = return_rates(result)
    if not players:
        raise ValueError("no player has rally figures")
    fig = new_figure(15, 4.2)
    a, b, c = fig.subplots(1, 3)
    x = np.arange(len(players))
    with np.errstate(invalid="ignore", divide="ignore"):
        rate = np.where(n > 0, 100 * k / n, np.nan)
    lo, hi = wilson95(k, n)
    a.bar(x, rate, yerr=[rate - 100 * lo, 100 * hi - rate], capsize=4, color="C0")
    for xi, kk, nn in zip(x, k, n):
        a.text(xi, 2, f"{int(kk)}/{int(nn)}", ha="center", color="white", fontsize=8)
    a.set_xticks(x, players)
    a.set_xlabel("player")
    a.set_ylim(0, 100)
    a.set_ylabel("robot returns / opponent strokes [%]")
    a.set_title("return rate (95 % Wilson interval)", fontsize=10)

    lengths = sorted({int(L) for p in players for L in result[p]["length_histogram"]})
    w = 0.8 / len(players)
    for i, p in enumerate(players):
        h = {int(L): v for L, v in result[p]["length_histogram"].items()}  # JSON keys are strings
        b.bar(np.arange(len(lengths)) + (i - (len(players) - 1) / 2) * w, [h.get(L, 0) for L in lengths], w,
              label=f"{p} ({result[p]['rallies']} rallies, mean {result[p]['mean_length']:.2f})")
    b.set_xticks(range(len(lengths)), [str(L) for L in lengths])
    b.set_xlabel("rally length [opponent strokes]")
    b.set_ylabel("rallies")
    b.yaxis.get_major_locator().set_params(integer=True)
    b.set_title("rally lengths", fontsize=10)
    b.legend(fontsize=7)

    share = np.array([[result[p]["true_hit_regions"].get(r, 0) for r in REGIONS] for p in players], float)
    share = 100 * share / np.maximum(share.sum(axis=1, keepdims=True), 1)
    bottom = np.zeros(len(players))
    for j, r in enumerate(REGIONS):
        c.bar(x, share[:, j], bottom=bottom, label=r)
        bottom += share[:, j]
    c.set_xticks(x, players)
    c.set_xlabel("player")
    c.set_ylim(0, 115)  # room for the legend above the bars
    c.set_yticks(range(0, 101, 20))
    c.set_ylabel("true hitting points [%]")
    c.set_title("robot region of the true hitting point", fontsize=10)
    c.legend(fontsize=8, loc="upper center", ncol=3)
    fig.suptitle("rallies against the simulated players (fixed middle pose)", fontsize=11)
    fig.tight_layout()
    save(fig, path)
