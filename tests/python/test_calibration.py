"""Camera calibrations on disk (OpenCV FileStorage YAML): the simulated rig's files, read back, put
each camera where the world config says and look at its target (checked in NumPy)."""

import numpy as np
import pytest

from ttbot import _core


def test_rig_calibrations_place_and_aim_every_camera(tmp_path):
    rig = _core.default_config()["world"]["cameras"]
    paths = _core.write_rig_calibrations(str(tmp_path))
    cams = rig["ball_cameras"] + rig["opponent_cameras"]
    assert [p.rsplit("/", 1)[1] for p in paths] == [c["name"] + ".yaml" for c in cams]
    for cam, path in zip(cams, paths):
        d = _core.read_calibration(path)
        assert d["camera_name"] == cam["name"]
        R, t = np.asarray(d["R"]), np.asarray(d["t"])
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and np.linalg.det(R) > 0
        assert np.allclose(-R.T @ t, cam["position"], atol=1e-12)
        # The target projects onto the principal point (pinhole, no distortion here).
        Xc = R @ np.asarray(cam["target"]) + t
        u = d["fx"] * Xc[0] / Xc[2] + d["cx"]
        v = d["fy"] * Xc[1] / Xc[2] + d["cy"]
        assert (u, v) == pytest.approx((d["cx"], d["cy"]), abs=1e-9)
        # Vertical field of view from fy and the image height.
        fovy = 2 * np.degrees(np.arctan(0.5 * d["image_size"][1] / d["fy"]))
        assert fovy == pytest.approx(cam["fovy_deg"], abs=1e-9)


def test_a_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(RuntimeError, match="no such calibration file"):
        _core.read_calibration(str(tmp_path / "nope.yaml"))
