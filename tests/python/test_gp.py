"""The target predictor's GP (python/ttbot/anticipation/): against finite differences, against
scikit-learn's exact GP, and the sparse model's exact limits; the model file's checks."""

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

from ttbot.anticipation import exact_gp, fit, samples, sparse_gp, target_model
from ttbot.anticipation.kernel import Hyper, Standardiser


def _data(n=240, d=5, seed=0):
    rng = np.random.default_rng(seed)
    U = rng.normal(size=(n, d))
    y = np.sin(1.5 * U[:, 0]) + 0.4 * U[:, 1] ** 2 - 0.3 * U[:, 2] + 0.05 * rng.normal(size=n)
    return U, y, rng


HYPER = Hyper(np.array([0.9, 1.7, 3.0, 2.2, 0.8]), 1.3, 0.02)


def test_marginal_likelihood_gradient_matches_finite_differences():
    U, y, _ = _data()
    theta = HYPER.theta
    _, g = exact_gp.log_marginal_likelihood(U, y - y.mean(), theta)
    eps = 1e-6
    fd = np.array([(exact_gp.log_marginal_likelihood(U, y - y.mean(), theta + eps * e, False)[0]
                    - exact_gp.log_marginal_likelihood(U, y - y.mean(), theta - eps * e, False)[0]) / (2 * eps)
                   for e in np.eye(len(theta))])
    np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-5)


def test_exact_gp_equals_scikit_learn():
    U, y, rng = _data()
    gp = exact_gp.ExactGP.fit(U, y, HYPER)
    kernel = (ConstantKernel(HYPER.signal_var, "fixed") * RBF(HYPER.length_scale, "fixed")
              + WhiteKernel(HYPER.noise_var, "fixed"))
    sk = GaussianProcessRegressor(kernel, alpha=0.0, optimizer=None).fit(U, y - gp.y_mean)
    Uq = rng.normal(size=(60, U.shape[1]))
    m, v = gp.predict(Uq)
    ms, ss = sk.predict(Uq, return_std=True)
    np.testing.assert_allclose(m, ms + gp.y_mean, atol=1e-6)
    np.testing.assert_allclose(np.sqrt(v), ss, atol=1e-6)
    # and the log marginal likelihood itself
    assert exact_gp.log_marginal_likelihood(U, y - gp.y_mean, HYPER.theta, False)[0] == pytest.approx(
        sk.log_marginal_likelihood_value_, abs=1e-6)


def test_sparse_with_one_block_is_the_exact_gp():
    U, y, rng = _data()
    ex = exact_gp.ExactGP.fit(U, y, HYPER)
    pic = sparse_gp.PicAxis.fit(U, y, HYPER, sparse_gp.single_block(U, U[:15]), ex.y_mean)
    Uq = rng.normal(size=(40, U.shape[1]))
    for a, b in zip(pic.predict(Uq), ex.predict(Uq)):
        np.testing.assert_allclose(a, b, atol=1e-9)


def test_sparse_with_every_sample_inducing_is_the_exact_gp():
    U, y, rng = _data(n=150)
    ex = exact_gp.ExactGP.fit(U, y, HYPER)
    part = sparse_gp.partition(U, len(U), 20, np.ones(U.shape[1]))
    assert part.n_blocks > 5 and np.array_equal(part.inducing, U)
    pic = sparse_gp.PicAxis.fit(U, y, HYPER, part, ex.y_mean, jitter=0.0)
    Uq = rng.normal(size=(40, U.shape[1]))
    for a, b in zip(pic.predict(Uq), ex.predict(Uq)):
        np.testing.assert_allclose(a, b, atol=1e-6)


def test_sparse_approaches_the_exact_gp_as_the_budget_grows():
    U, y, rng = _data(n=400)
    ex = exact_gp.ExactGP.fit(U, y, HYPER)
    Uq = rng.normal(size=(200, U.shape[1]))
    m_ex = ex.predict(Uq, return_var=False)
    rms = []
    for B in (10, 40, 160):
        pic = sparse_gp.PicAxis.fit(U, y, HYPER, sparse_gp.partition(U, B, 40, HYPER.length_scale), ex.y_mean)
        rms.append(np.sqrt(np.mean((pic.predict(Uq, return_var=False) - m_ex) ** 2)))
    assert rms[0] > rms[1] > rms[2]
    assert rms[2] < 0.1 * np.std(y)


def test_blocks_stay_within_their_bound_as_the_data_grow():
    U, _, rng = _data(n=500)
    part = sparse_gp.partition(U[:200], 30, 25, np.ones(5))
    assert np.bincount(part.block_of).max() <= 25
    grown = part.grow(U)
    sizes = np.bincount(grown.block_of)
    assert len(grown.block_of) == 500 and sizes.min() >= 1 and sizes.max() <= 25
    assert np.array_equal(grown.inducing, part.inducing)  # the budget B stays
    # a query goes to the nearest centre
    q = rng.normal(size=(30, 5))
    d2 = ((q[:, None, :] - grown.centers[None]) ** 2).sum(-1)
    np.testing.assert_array_equal(sparse_gp.assign_blocks(q, grown.centers, grown.scale), d2.argmin(1))


def test_the_fit_finds_the_irrelevant_inputs():
    """y depends on inputs 0 and 1 only: their length scales come out far shorter than 2's and 3's."""
    rng = np.random.default_rng(3)
    U = rng.normal(size=(300, 4))
    y = np.sin(2 * U[:, 0]) + 0.5 * U[:, 1] + 0.05 * rng.normal(size=300)
    h = exact_gp.optimise(U, y - y.mean(), restarts=2, seed=1)
    assert max(h.length_scale[:2]) * 5 < min(h.length_scale[2:])
    assert h.noise_var == pytest.approx(0.05 ** 2, rel=0.5)


def test_the_search_gives_the_same_hyperparameters_in_workers_as_in_process():
    """Each start runs on one BLAS thread wherever it runs, so two worker processes find exactly
    what one process does; and the best start is the one with the highest log p."""
    rng = np.random.default_rng(4)
    U = rng.normal(size=(120, 3))
    y = np.sin(U[:, 0]) + 0.1 * rng.normal(size=120)
    jobs = exact_gp.jobs_for(U, y - y.mean(), restarts=2, seed=3)
    one = [exact_gp.run_job(j) for j in jobs]
    h1 = exact_gp.optimise(U, y - y.mean(), restarts=2, seed=3, workers=1)
    h2 = exact_gp.optimise(U, y - y.mean(), restarts=2, seed=3, workers=2)
    np.testing.assert_array_equal(h1.theta, h2.theta)
    best = max(one, key=lambda r: r[0])
    np.testing.assert_array_equal(h1.theta, Hyper.from_theta(best[1]).theta)
    assert all(exact_gp.log_marginal_likelihood(U, y - y.mean(), h1.theta, False)[0] >= v - 1e-9 for v, _, _ in one)


def _small_model():
    rng = np.random.default_rng(5)
    X = rng.normal(size=(300, 15))
    Y = np.c_[np.tanh(X[:, 0]) + 0.2 * X[:, 4], 0.1 * X[:, 9]] + 0.02 * rng.normal(size=(300, 2))
    s = samples.Samples(X, Y, np.arange(300) // 10, np.zeros(300))
    return fit.fit(s, fit.FitOptions(budget=20, max_block=16, n_opt=150, restarts=1)), rng


def test_model_file_round_trip(tmp_path):
    model, rng = _small_model()
    path = model.save(tmp_path / "gp.model", version=7)
    back = target_model.TargetModel.load(path)
    Xq = rng.normal(size=(20, 15))
    for a, b in zip(model.predict(Xq), back.predict(Xq)):
        np.testing.assert_array_equal(a, b)
    assert back.n_strokes == 30 and target_model.read_message(path).version == 7


@pytest.mark.parametrize("field,value,reason", [
    ("length_scale", "nan", "length_scale has a non-finite value"),
    ("n_inputs", 14, "n_inputs 14: FEATURES_STROKE has 15 inputs"),
    ("checksum", 12345, "checksum 12345 != payload's"),
    ("noise_var", -1.0, "noise_var must be > 0"),
])
def test_a_bad_model_is_refused_naming_what_is_wrong(tmp_path, field, value, reason):
    model, _ = _small_model()
    m = model.message(version=1)
    if field == "length_scale":
        m.length_scale[1][3] = float("nan")
    elif field == "noise_var":
        m.noise_var[0] = value
    else:
        setattr(m, field, value)
    if field != "checksum":
        from ttbot import models
        m.checksum = models.checksum(models.gp_payload(m))  # only the named defect
    with pytest.raises(target_model.ModelFileError, match=reason.replace("(", r"\(")):
        target_model.TargetModel.from_message(m)


def test_a_data_directory_without_the_sets_says_which_are_missing(tmp_path):
    from ttbot.anticipation import cross_validation as cv
    from ttbot.dataset import manifest as mf

    with pytest.raises(FileNotFoundError, match="no manifest.json"):
        cv.load_sets(tmp_path, ["knowledge_base"])
    m = mf.new(1, "x: 1\n")
    mf.write(tmp_path, m)
    with pytest.raises(KeyError, match="missing sets knowledge_base, other_players"):
        cv.load_sets(tmp_path, ["knowledge_base", "other_players"])


def test_standardiser_keeps_a_constant_input():
    X = np.c_[np.arange(5.0), np.full(5, 2.0)]
    st = Standardiser.fit(X)
    U = st(X)
    assert np.allclose(U[:, 1], 0.0) and np.isclose(U[:, 0].std(), 1.0)


def test_swing_start_follows_the_robots_detector():
    """perception/swing_detector.h: the first frame at >= 0.5 m/s after >= 3 frames below 0.25 m/s;
    a later rest-then-rise replaces it; a rise without the rest does not count."""
    speed = np.array([0.1, 0.1, 0.3, 0.6, 0.9, 0.1, 0.1, 0.1, 0.7, 1.0, 0.2, 0.6])
    # frame 3 rises after only 2 rest frames (the 0.3 resets nothing but is no rest either)
    utime = np.arange(len(speed)) * 16_667
    out = samples.swing_start_utime(utime, speed)
    expected = np.full(len(speed), -1)
    expected[8:] = utime[8]  # 3 rest frames (5, 6, 7) before frame 8; frame 11 had one rest frame only
    np.testing.assert_array_equal(out, expected)


def test_swing_constants_are_the_default_configs():
    from ttbot import paths
    import yaml

    cfg = yaml.safe_load(paths.default_config().read_text())["perception"]["swing"]
    assert (cfg["start_speed"], cfg["rest_speed"], cfg["rest_frames"]) == (
        samples.SWING_START_SPEED, samples.SWING_REST_SPEED, samples.SWING_REST_FRAMES)


def test_cpp_predictor_equals_python_with_the_swing_input(tmp_path):
    """A FEATURES_STROKE_SWING model (16 inputs): ttbot-rt's predictor (through _core) equals the
    Python model to 1e-9, and both answer with the prior where no swing was seen (NaN)."""
    from ttbot import _core

    rng = np.random.default_rng(8)
    X = np.c_[rng.normal(size=(400, 15)), rng.uniform(0.0, 0.45, 400)]
    Y = np.c_[np.tanh(X[:, 0] + 3 * X[:, 15]), 0.1 * X[:, 9]] + 0.02 * rng.normal(size=(400, 2))
    t_hit = np.clip(0.45 - X[:, 15] + 0.03 * rng.normal(size=400), 0.0, None)  # so the calibration has its bins
    model = fit.fit(samples.Samples(X, Y, np.arange(400) // 8, t_hit),
                    fit.FitOptions(budget=25, max_block=20, n_opt=150, restarts=1))
    assert model.feature_set == target_model.FEATURES_STROKE_SWING
    assert model.calibration.n_bins == 8 and np.ptp(model.calibration.scale) > 0.1
    path = model.save(tmp_path / "swing.model", version=3)
    cpp = _core.GpTargetPredictor.from_file(str(path))
    Xq = np.c_[rng.normal(size=(60, 15)), rng.uniform(0.0, 0.45, 60)]
    Xq[::7, 15] = np.nan
    (m_py, v_py), (m_cpp, v_cpp) = model.predict(Xq), cpp.predict(Xq)
    np.testing.assert_allclose(m_cpp, m_py, rtol=0, atol=1e-9)
    np.testing.assert_allclose(v_cpp, v_py, rtol=0, atol=1e-9)
    prior_m, prior_v = model.prior()
    np.testing.assert_array_equal(m_py[::7], np.tile(prior_m, (len(m_py[::7]), 1)))
    np.testing.assert_array_equal(v_py[::7], np.tile(prior_v, (len(v_py[::7]), 1)))
    assert np.abs(m_py[1:7, 0] - prior_m[0]).max() > 0.05  # elsewhere it is not the prior


def test_wilson_interval_of_the_coverage():
    from ttbot.anticipation.cross_validation import wilson95

    lo, hi = wilson95(95, 100)  # the textbook case: 0.888 to 0.978
    assert lo == pytest.approx(0.8882, abs=2e-4) and hi == pytest.approx(0.9785, abs=2e-4)
    assert wilson95(0, 10)[0] == pytest.approx(0.0, abs=1e-12) and wilson95(10, 10)[1] == pytest.approx(1.0, abs=1e-12)


def test_the_variance_calibration_gives_each_phase_its_coverage():
    """Noise 4x larger late in the stroke than early: one noise level makes the late intervals too
    narrow and the early ones too wide; the phase-binned scale (calibration.py) brings both to 95 %
    on fresh samples. The phase is one input (the regression recovers it)."""
    rng = np.random.default_rng(11)

    def draw(n):
        X = rng.normal(size=(n, 15))
        t = rng.uniform(0.0, 0.4, n)
        X[:, 14] = t
        sd = np.where(t < 0.2, 0.02, 0.08)
        Y = np.c_[np.tanh(X[:, 0]), 0.2 * X[:, 3]] + sd[:, None] * rng.normal(size=(n, 2))
        return samples.Samples(X, Y, np.arange(n) // 6, t), t

    s, _ = draw(900)
    opt = fit.FitOptions(budget=30, max_block=32, n_opt=300, restarts=1, var_bins=4)
    model = fit.fit(s, opt)
    plain = fit.fit(s, fit.FitOptions(**{**opt.__dict__, "var_folds": 0}), hypers=model.hypers)
    assert plain.calibration is None and model.calibration.n_bins == 4
    fresh, t = draw(4000)
    late, early = t >= 0.2, t < 0.2
    for m, want in ((plain, None), (model, (0.92, 0.98))):
        mean, var = m.predict(fresh.X)
        inside = np.abs(fresh.Y - mean) <= 1.959964 * np.sqrt(var)
        cover_late, cover_early = inside[late].mean(0), inside[early].mean(0)
        if want is None:  # one noise level: too narrow late, too wide early, on both axes
            assert (cover_late < 0.90).all() and (cover_early > 0.99).all(), (cover_late, cover_early)
        else:
            assert ((want[0] <= cover_late) & (cover_late <= want[1])).all(), cover_late
            assert ((want[0] <= cover_early) & (cover_early <= want[1])).all(), cover_early


def test_calibration_options_are_checked_before_the_fit_and_update_keeps_it():
    from ttbot.anticipation import calibration

    s = samples.Samples(np.zeros((4, 15)), np.zeros((4, 2)), np.arange(4), np.zeros(4))
    for folds, bins, msg in ((1, 8, "var_folds 1"), (5, 0, "var_bins 0"), (5, 65, "var_bins 65")):
        with pytest.raises(ValueError, match=msg):
            fit.fit(s, fit.FitOptions(var_folds=folds, var_bins=bins))
    rng = np.random.default_rng(2)
    X = rng.normal(size=(240, 15))
    Y = np.c_[np.tanh(X[:, 0]), 0.1 * X[:, 2]] + 0.02 * rng.normal(size=(240, 2))
    t = rng.uniform(0.0, 0.4, 240)
    model = fit.fit(samples.Samples(X, Y, np.arange(240) // 8, t), fit.FitOptions(budget=15, max_block=16, n_opt=100,
                                                                                   restarts=0, var_bins=3))
    grown = fit.update(model, samples.Samples(X[:40] + 0.1, Y[:40], 100 + np.arange(40) // 8, t[:40]))
    assert grown.calibration is model.calibration and len(grown.U) == 280
    assert calibration.bin_starts(np.full(50, 0.2) + 1e-12 * np.arange(50), 4).tolist() == [0.2]  # near-constant: one bin
