"""Training of the opponent-racket CRF tracker (Wang et al., IROS 2011, §III-A), ``ttbot train-racket``.

1. Labelled frames: the C++ core plays ``strokes`` strokes of the simulated opponent, renders
   the three opponent cameras and labels every frame with the window centred on the projected
   true racket centre (``_core.record_racket_training_set``; imaging/racket_stroke_recorder.h).
2. Colour palette: k-means with K = 100 centres over HSV samples of those frames, in the HSV
   cone (s·v·cos h, s·v·sin h, v) so that reds do not split at the hue wrap and the hue of grey
   pixels does not count (perception/color_palette.h says the same).
3. α (K unary weights) and β (2 pairwise weights) by maximum likelihood of the labelled
   configuration sequences under the linear-chain CRF, with an L2 prior:
       maximise  (1/N) Σ_sequences log P(θ*_1..T | I_1..T) − (λ/2) ‖(α, β)‖²
   The log-likelihood and its gradient (empirical − expected features, by forward–backward)
   come from the C++ core (perception/racket_crf_learning.h); scipy's L-BFGS-B optimises.
4. colour_threshold: the α level that best separates (F1) the true rubber-face pixels from the
   rest inside the labelled windows; the tracker's RacketMask uses it.

The model file (YAML, perception/racket_tracker_model.h) is what ttbot-rt loads; the default one
ships as config/racket_tracker.yaml (``ttbot train-racket --out config/racket_tracker.yaml``).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
from scipy.cluster.vq import kmeans2
from scipy.optimize import minimize

from ttbot import file_manifest, progress

logger = logging.getLogger(__name__)


@dataclass
class TrainOptions:
    strokes: int = 10
    seed: int = 1
    player: str = "A"
    bins: int = 100
    kmeans_samples: int = 60000
    window_px: int = 32
    step_px: int = 4
    max_displacement_px: int = 32
    l2: float = 1e-4           # λ of the prior, per frame of data
    max_iterations: int = 50
    beta0: float = -0.05


@dataclass
class TrainResult:
    model: Dict
    frames: int
    sequences: int
    cuts: int
    log_likelihood_per_frame: List[float] = field(default_factory=list)  # per L-BFGS iteration, from the start
    seconds: Dict[str, float] = field(default_factory=dict)


def hsv_to_cone(hsv: np.ndarray) -> np.ndarray:
    """(h [deg], s, v) → (s v cos h, s v sin h, v), as ColorPalette::Embed."""
    h = np.radians(hsv[:, 0])
    c = hsv[:, 1] * hsv[:, 2]
    return np.stack([c * np.cos(h), c * np.sin(h), hsv[:, 2]], axis=1)


def cone_to_hsv(e: np.ndarray) -> np.ndarray:
    v = np.clip(e[:, 2], 0.0, 1.0)
    chroma = np.hypot(e[:, 0], e[:, 1])
    s = np.where(v > 1e-9, np.clip(chroma / np.maximum(v, 1e-9), 0.0, 1.0), 0.0)
    h = np.degrees(np.arctan2(e[:, 1], e[:, 0])) % 360.0
    return np.stack([h, s, v], axis=1)


def learn_palette(samples_hsv: np.ndarray, bins: int, seed: int) -> np.ndarray:
    """K-means centres (K, 3) as HSV."""
    rng = np.random.default_rng(seed)
    centres, _ = kmeans2(hsv_to_cone(samples_hsv), bins, iter=30, minit="++", seed=rng, missing="warn")
    return cone_to_hsv(centres)


def choose_threshold(alpha: np.ndarray, face_counts: np.ndarray) -> float:
    """The α level t maximising F1 of {α[bin] ≥ t} against the true face pixels in the windows."""
    order = np.argsort(-alpha)
    face = np.cumsum(face_counts[order, 0])
    other = np.cumsum(face_counts[order, 1])
    total_face = max(face_counts[:, 0].sum(), 1.0)
    f1 = 2 * face / (total_face + face + other)
    k = int(np.argmax(f1))
    # Midway to the next lower weight, so that the chosen bins pass and the next one does not.
    nxt = alpha[order[k + 1]] if k + 1 < len(order) else alpha[order[k]] - 1.0
    return float(0.5 * (alpha[order[k]] + nxt))


def fit(training_set, options: TrainOptions, history: Optional[List[float]] = None):
    """α, β by L-BFGS-B on the penalised mean log-likelihood; returns (alpha, beta, scipy result)."""
    K = training_set.bins
    n = float(training_set.frames)

    def objective(w):
        ll, ga, gb = training_set.log_likelihood(w[:K].tolist(), [float(w[K]), float(w[K + 1])])
        f = -ll / n + 0.5 * options.l2 * float(w @ w)
        g = -np.concatenate([ga, gb]) / n + options.l2 * w
        return f, g

    w0 = np.concatenate([np.zeros(K), [options.beta0, options.beta0]])
    if history is not None:
        history.append(training_set.log_likelihood(w0[:K].tolist(), list(w0[K:]), False)[0] / n)

    with progress.bar(options.max_iterations, "L-BFGS (alpha, beta)", unit="it") as bar:
        def callback(w):
            bar.update()
            if history is not None:
                history.append(training_set.log_likelihood(w[:K].tolist(), list(w[K:]), False)[0] / n)

        res = minimize(objective, w0, jac=True, method="L-BFGS-B", callback=callback,
                       options={"maxiter": options.max_iterations})
    return res.x[:K], res.x[K:], res


def train(options: TrainOptions) -> TrainResult:
    from ttbot import _core

    sec = {}
    t0 = time.monotonic()
    # One C++ call (a few seconds for 10 strokes): Ctrl-C takes effect when it returns.
    logger.info("recording %d strokes of player %s (three rendered opponent cameras)", options.strokes, options.player)
    ts, cuts = _core.record_racket_training_set(options.strokes, options.seed, options.player, options.window_px,
                                                options.step_px, options.max_displacement_px)
    if ts.frames == 0:
        raise ValueError("train-racket: the recording holds no labelled frames")
    sec["record"] = time.monotonic() - t0
    t0 = time.monotonic()
    logger.info("%d labelled frames in %.1f s; colour palette (k-means, K = %d)", ts.frames, sec["record"], options.bins)
    palette = learn_palette(ts.sample_hsv(options.kmeans_samples, options.seed), options.bins, options.seed)
    ts.set_palette(palette)
    sec["palette"] = time.monotonic() - t0
    t0 = time.monotonic()
    history: List[float] = []
    alpha, beta, _ = fit(ts, options, history)
    sec["fit"] = time.monotonic() - t0
    model = {
        "palette": palette.tolist(),
        "alpha": alpha.tolist(),
        "beta": beta.tolist(),
        "window_px": options.window_px,
        "step_px": options.step_px,
        "max_displacement_px": options.max_displacement_px,
        "colour_threshold": choose_threshold(alpha, np.asarray(ts.face_counts())),
    }
    return TrainResult(model=model, frames=ts.frames, sequences=ts.n_sequences, cuts=cuts,
                       log_likelihood_per_frame=history, seconds=sec)


def save_model(out, model: Dict) -> None:
    """Writes the model file atomically: an interrupted write leaves the old file (or none), not
    half a model that ttbot-rt would refuse."""
    from ttbot import _core

    from ttbot import atomic_io

    atomic_io.clean_stale(out)  # the C++ writer is atomic (common/atomic_file.h); a killed one's leftovers go
    _core.save_racket_tracker_model(str(out), model)


def run_cli(out: str, strokes: int, seed: int) -> int:
    r = train(TrainOptions(strokes=strokes, seed=seed))
    with file_manifest.updating(out):  # OUT.manifest.json
        save_model(out, r.model)
    ll = r.log_likelihood_per_frame
    print(f"{out}: {r.frames} labelled frames in {r.sequences} sequences ({r.cuts} cuts) from {strokes} strokes; "
          f"log-likelihood per frame {ll[0]:.3f} -> {ll[-1]:.3f} in {len(ll) - 1} iterations; "
          f"beta {np.round(r.model['beta'], 4).tolist()}, colour threshold {r.model['colour_threshold']:.3f}; "
          + ", ".join(f"{k} {v:.1f} s" for k, v in r.seconds.items()))
    return 0
