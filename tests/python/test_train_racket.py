"""The racket tracker's training job (ttbot.perception.train_racket) on a small recording: the
learnt α puts the red rubber's colour bins well above the background's, the likelihood rises
during training, the model file loads in C++ and the cone embedding inverts."""

import numpy as np
import pytest

from ttbot import _core
from ttbot.perception import train_racket as tr


@pytest.fixture(scope="module")
def small_training():
    opts = tr.TrainOptions(strokes=2, seed=3, kmeans_samples=20000, max_iterations=12)
    return tr.train(opts)


def _bins(model, bgr):
    return _core.palette_bins(np.asarray(model["palette"]), np.asarray(bgr, dtype=np.uint8))


def test_alpha_separates_racket_from_background_colours(small_training):
    model = small_training.model
    alpha = np.asarray(model["alpha"])
    rng = np.random.default_rng(0)
    # The red rubber as the renderer draws it: its colour with the sensor noise (3 grey levels).
    red = np.clip(np.array([40, 35, 195]) + rng.normal(0, 3, (2000, 3)), 0, 255)
    red_bins, counts = np.unique(_bins(model, red), return_counts=True)
    main_red = red_bins[counts >= 0.1 * counts.sum()]  # the bins holding most rubber pixels
    background = [[95, 55, 20], [50, 62, 118], [70, 50, 25], [120, 118, 112], [235, 235, 235]]
    bg_bins = np.unique(_bins(model, np.clip(np.repeat(background, 200, axis=0) + rng.normal(0, 3, (1000, 3)), 0, 255)))
    print("alpha of the rubber's bins", np.round(alpha[main_red], 2), "max alpha of background bins",
          round(float(alpha[bg_bins].max()), 2))
    assert alpha[main_red].min() > alpha[bg_bins].max() + 1.0
    # The threshold keeps the rubber and rejects the background.
    assert alpha[main_red].min() >= model["colour_threshold"] > alpha[bg_bins].max()


def test_likelihood_increases_during_training(small_training):
    ll = np.asarray(small_training.log_likelihood_per_frame)
    print("log-likelihood per frame", np.round(ll, 3))
    assert len(ll) >= 5
    assert ll[-1] > ll[0] + 1.0
    assert np.all(np.diff(ll) > -0.05)  # no real step backwards (the prior may cost a little)


def test_model_file_round_trip(small_training, tmp_path):
    path = tmp_path / "racket.yaml"
    _core.save_racket_tracker_model(str(path), small_training.model)
    back = _core.load_racket_tracker_model(str(path))
    np.testing.assert_allclose(back["alpha"], small_training.model["alpha"], rtol=0, atol=0)
    assert len(back["palette"]) == 100
    tracker = _core.RacketCrfTracker(str(path))
    assert tracker.confidence == 0.0
    with pytest.raises(Exception, match="alpha"):
        _core.save_racket_tracker_model(str(path), dict(small_training.model, alpha=[1.0]))


def test_cone_embedding_inverts():
    rng = np.random.default_rng(1)
    hsv = np.stack([rng.uniform(0, 360, 500), rng.uniform(0.05, 1, 500), rng.uniform(0.05, 1, 500)], axis=1)
    back = tr.cone_to_hsv(tr.hsv_to_cone(hsv))
    np.testing.assert_allclose(back[:, 1:], hsv[:, 1:], atol=1e-12)
    np.testing.assert_allclose(np.cos(np.radians(back[:, 0] - hsv[:, 0])), 1.0, atol=1e-12)
