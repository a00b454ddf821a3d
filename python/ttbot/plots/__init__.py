"""The PNGs of the evaluations' ``--plot PNG`` and of ``ttbot figures``.

One module per figure family, each with ``draw(result, png_path)`` taking exactly what its command
writes with ``--json`` (parsed), so a figure can be redrawn from a saved result:

    launcher_plot        ttbot eval launcher [--matrix]   one run's rates, or the pose x region matrix (Fig. 6)
    reaction_curve_plot  ttbot eval reaction-curve        success against the reaction time (Fig. 8)
    cue_plot             ttbot dataset cues               the ridge reference's X error against time to the hit
    perception_plot      ttbot eval perception            ball, filter, hitting-point and racket error curves
    rallies_plot         ttbot rallies                    per-player return rates, rally lengths, regions
    soak_plot            ttbot soak                       ttbot-rt's resident memory over the soak, its trend after the warm-up

The figures of the learning jobs stay next to them (``anticipation.plot``, ``anticipation.reaction_plot``,
``anticipation.online_play``, ``striking.experiment``); :mod:`ttbot.plots.figures` maps every
figure of ``docs/figures`` to its draw function.

Figures are built on ``matplotlib.figure.Figure`` directly: no pyplot, no global backend state (Agg
renders them), so drawing is safe in any process.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Tuple

import numpy as np

Z95 = 1.959963984540054


def new_figure(width: float, height: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height))


def save(fig, path, dpi: int = 110) -> Path:
    """Writes `fig` to `path` as PNG, creating its folder; atomically (the project's write_atomic),
    so an interrupted command never leaves half a PNG."""
    from ttbot import atomic_io

    path = Path(path)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format="png")
    atomic_io.write_bytes(path, buf.getvalue())
    return path


def wilson95(k, n) -> Tuple[np.ndarray, np.ndarray]:
    """Wilson score 95 % interval (lo, hi) of k successes in n, elementwise; nan where n = 0.
    (The same formula as ``anticipation.cross_validation.wilson95``, vectorised, without
    importing the GP stack into a plot.)"""
    k, n = np.asarray(k, float), np.asarray(n, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        p, z2 = k / n, Z95 ** 2
        centre = (p + z2 / (2 * n)) / (1 + z2 / n)
        half = Z95 * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return centre - half, centre + half
