"""The C++ GP target predictor (prediction/gp_target_predictor.h) through ttbot._core, against the
Python reference it reproduces (ttbot.anticipation.sparse_gp.PicAxis), and the gp model kind of
ttbot.models against the C++ wire code:

- a PIC model fitted in Python (k-means inducing inputs, bounded blocks) and carried by a
  gp_target_model_t predicts in C++ what PicAxis.predict predicts, mean and variance, both axes;
- the canonical payload bytes ttbot.models computes with NumPy ('<f8', '<i4') have the CRC-32 the
  C++ code computes (wire/gp_model_message.h), for random messages;
- a stamped message and a model file load; bad ones raise ValueError with ttbot-rt's reason.
"""

import numpy as np
import pytest

from ttbot import _core, models, msgs
from ttbot.anticipation.kernel import Hyper, Standardiser
from ttbot.anticipation.sparse_gp import DEFAULT_JITTER, PicAxis, partition


def _message(U, Y, std, hypers, part, y_mean, n_strokes=0):
    m = msgs.gp_target_model_t()
    m.kind = msgs.model_status_t.KIND_GP
    m.feature_set = msgs.gp_target_model_t.FEATURES_STROKE
    m.n_inputs = U.shape[1]
    m.n_train = len(U)
    m.n_inducing = len(part.inducing)
    m.n_blocks = part.n_blocks
    m.n_strokes = n_strokes
    m.input_mean = list(std.mean)
    m.input_scale = list(std.scale)
    m.train_u = U.tolist()
    m.block_of = [int(b) for b in part.block_of]
    m.block_scale = list(part.scale)
    m.block_center = part.centers.tolist()
    m.inducing_u = part.inducing.tolist()
    m.target_mean = list(y_mean)
    m.train_y = Y.T.tolist()
    m.length_scale = [list(h.length_scale) for h in hypers]
    m.signal_var = [h.signal_var for h in hypers]
    m.noise_var = [h.noise_var for h in hypers]
    m.jitter = DEFAULT_JITTER
    m.n_var_bins, m.phase_bias, m.phase_weights = 0, 0.0, [0.0] * U.shape[1]  # no calibration
    m.var_bin_start, m.var_scale = [], [[], []]
    return m


def _with(rows, i, j, value):
    """rows (a decoded message's tuples) as lists, element [i][j] replaced."""
    out = [list(r) for r in rows]
    out[i][j] = value
    return out


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(5)
    n = 500
    X = rng.normal(size=(n, 15)) * rng.uniform(0.1, 2.0, 15) + rng.normal(size=15)
    std = Standardiser.fit(X)
    U = std(X)
    Y = np.c_[0.3 * np.sin(U[:, 0] + 0.5 * U[:, 3]) + 0.1 * U[:, 5],
              0.9 + 0.2 * np.cos(U[:, 1]) - 0.1 * U[:, 9] * U[:, 2]] + 0.02 * rng.normal(size=(n, 2))
    hypers = [Hyper(rng.uniform(2.0, 5.0, 15), 0.06, 5e-4), Hyper(rng.uniform(2.0, 5.0, 15), 0.04, 4e-4)]
    scale = np.sqrt(hypers[0].length_scale * hypers[1].length_scale)
    part = partition(U, n_inducing=40, max_block=32, scale=scale, seed=0)
    y_mean = Y.mean(0)
    axes = [PicAxis.fit(U, Y[:, a], hypers[a], part, float(y_mean[a])) for a in range(2)]
    m = _message(U, Y, std, hypers, part, y_mean, n_strokes=50)
    return {"X": X, "std": std, "axes": axes, "message": m, "rng": rng}


def test_cpp_predicts_what_the_python_pic_reference_predicts(fitted):
    data = models.encode("gp", {"message": fitted["message"]}, version=12)
    p = _core.GpTargetPredictor.from_bytes(data)
    assert p.version == 12
    assert p.n_blocks == fitted["message"].n_blocks and p.max_block <= 32
    rng = fitted["rng"]
    X = fitted["X"]
    # New inputs, and inputs next to training samples (where each block's exact part matters).
    Xq = np.r_[X[rng.integers(0, len(X), 40)] + 0.01 * rng.normal(size=(40, 15)) * X.std(0),
               X.mean(0) + rng.normal(size=(40, 15)) * X.std(0)]
    mean, var = p.predict(Xq)
    assert mean.shape == var.shape == (80, 2)
    Uq = fitted["std"](Xq)
    for a, ax in enumerate(fitted["axes"]):
        m_ref, v_ref = ax.predict(Uq)
        np.testing.assert_allclose(mean[:, a], m_ref, rtol=0, atol=1e-9)
        np.testing.assert_allclose(var[:, a], v_ref, rtol=0, atol=1e-9)
    assert np.all(var > 0) and np.ptp(mean[:, 0]) > 0.05  # a real model, not a constant


def test_python_payload_checksum_equals_the_cpp_one(fitted):
    rng = np.random.default_rng(1)
    base = fitted["message"]
    for trial in range(5):
        m = msgs.gp_target_model_t.decode(base.encode())
        m.train_u = (np.asarray(m.train_u) + rng.normal(size=(m.n_train, 15))).tolist()
        m.train_y = (np.asarray(m.train_y) * rng.uniform(0.5, 2.0)).tolist()
        m.n_strokes = int(rng.integers(0, 10**6))
        m.jitter = float(rng.uniform(0, 1e-6))
        if trial == 4:
            m.length_scale = _with(m.length_scale, 1, 3, float("nan"))  # bits as they are, NaN included
        py = models.checksum(models.gp_payload(m))
        assert py == _core.gp_model_checksum(m.encode())
        m.train_u = _with(m.train_u, 0, 0, m.train_u[0][0] + 1e-9)
        assert models.checksum(models.gp_payload(m)) != py


def test_a_model_file_loads_and_bad_models_are_refused_with_the_reason(fitted, tmp_path):
    m = models.message("gp", {"message": fitted["message"]}, version=3)
    path = tmp_path / "target.gp"
    path.write_bytes(m.encode())
    assert _core.GpTargetPredictor.from_file(str(path)).version == 3
    assert models.message("gp", path, version=4).checksum == m.checksum  # load = the file's message

    bad = msgs.gp_target_model_t.decode(m.encode())
    bad.length_scale = _with(bad.length_scale, 1, 3, float("nan"))
    bad.checksum = models.checksum(models.gp_payload(bad))
    with pytest.raises(ValueError, match=r"^length_scale\[1\]\[3\] is nan$"):
        _core.GpTargetPredictor.from_bytes(bad.encode())
    path.write_bytes(bad.encode())
    with pytest.raises(ValueError, match=r"target\.gp: length_scale\[1\]\[3\] is nan$"):
        _core.GpTargetPredictor.from_file(str(path))
    stale = msgs.gp_target_model_t.decode(m.encode())
    stale.noise_var = [1e-3, 2e-3]  # the checksum is of the old payload
    with pytest.raises(ValueError, match=r"^checksum \d+ != payload's \d+$"):
        _core.GpTargetPredictor.from_bytes(stale.encode())
    with pytest.raises(ValueError, match="truncated"):
        _core.GpTargetPredictor.from_bytes(m.encode()[:-3])
