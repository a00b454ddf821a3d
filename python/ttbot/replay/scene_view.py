"""The scene view: ttbot's MJCF scene (``build_scene_mjcf``) rendered offscreen with the PyPI
``mujoco`` package, posed from a log, and the pinhole projection of that render (for overlays).

The arm takes the logged joint angles (``TT_ROBOT_STATE.q``); the ball and the opponent's racket
are mocap bodies set from their truth channels. The opponent's racket truth holds the blade's
centre and normal only, so its handle is drawn in the blade plane pointing as far down as the
plane allows (a racket's roll about its normal is invisible in the images anyway: the blade is a
disc).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ttbot.replay import gl_backend


@dataclass
class ViewPoint:
    """MuJoCo's free camera: looks at `lookat` from `distance` [m], turned by azimuth and
    elevation [deg] (MuJoCo's convention: azimuth 0 looks along +x, elevation < 0 from above)."""

    lookat: Tuple[float, float, float] = (-0.4, 0.0, 0.9)
    distance: float = 3.7
    azimuth: float = 90.0  # from the −y side: the robot on the left, the opponent on the right
    elevation: float = -18.0


def _yaml(d) -> str:
    import yaml

    return yaml.safe_dump(d, sort_keys=False)


def racket_quaternion(normal: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a blade whose local z is `normal` and local x (the handle) points down in
    the blade plane: the frame of the scene's opponent_racket body."""
    import mujoco

    z = np.asarray(normal, dtype=float)
    z = z / (np.linalg.norm(z) or 1.0)
    down = np.array([0.0, 0.0, -1.0])
    x = down - down.dot(z) * z
    if np.linalg.norm(x) < 1e-6:  # blade flat: the handle towards the opponent's side
        x = np.array([1.0, 0.0, 0.0]) - z[0] * z
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([x, y, z]).ravel())
    return quat


class SceneView:
    """Renders the scene of `config` (the nested dict of ``_core.load_config``) at width x height."""

    def __init__(self, config: dict, width: int = 640, height: int = 360, view: Optional[ViewPoint] = None):
        gl_backend.choose()
        import mujoco
        from ttbot import _core

        world = config["world"]
        xml = _core.build_scene_mjcf(_yaml(world["table"]), _yaml(world["racket"]), _yaml(world["wam"]),
                                     _yaml(world["cameras"]))
        self._mj = mujoco
        self.model = mujoco.MjModel.from_xml_string(xml)
        # The scene's offscreen buffer is 1280 x 960; a bigger video needs a bigger one.
        self.model.vis.global_.offwidth = max(self.model.vis.global_.offwidth, width)
        self.model.vis.global_.offheight = max(self.model.vis.global_.offheight, height)
        # The scene has one ceiling light; a brighter headlight lights the side the camera sees.
        self.model.vis.headlight.ambient[:] = 0.35
        self.model.vis.headlight.diffuse[:] = 0.55
        self.data = mujoco.MjData(self.model)
        self.width, self.height = width, height
        self.renderer = mujoco.Renderer(self.model, height, width)
        # Shadows and reflections cost most of a software (llvmpipe) frame and show nothing new.
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        self.camera = mujoco.MjvCamera()
        v = view or ViewPoint()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.lookat[:] = v.lookat
        self.camera.distance, self.camera.azimuth, self.camera.elevation = v.distance, v.azimuth, v.elevation
        self._ball_mocap = int(self.model.body("ball").mocapid[0])
        self._racket_mocap = int(self.model.body("opponent_racket").mocapid[0])
        self._nq_arm = 7

    def pose(self, q: Optional[np.ndarray], ball: Optional[np.ndarray], racket_center: Optional[np.ndarray],
             racket_normal: Optional[np.ndarray]) -> None:
        """Poses the scene; a None ball or racket is moved out of sight (under the floor)."""
        mj = self._mj
        if q is not None:
            self.data.qpos[: self._nq_arm] = q
        self.data.mocap_pos[self._ball_mocap] = ball if ball is not None else (0.0, 0.0, -5.0)
        if racket_center is not None and racket_normal is not None:
            self.data.mocap_pos[self._racket_mocap] = racket_center
            self.data.mocap_quat[self._racket_mocap] = racket_quaternion(racket_normal)
        else:
            self.data.mocap_pos[self._racket_mocap] = (0.0, 0.0, -5.0)
        mj.mj_kinematics(self.model, self.data)

    def render(self) -> np.ndarray:
        """The frame as RGB (height, width, 3) uint8, top row first."""
        self.renderer.update_scene(self.data, camera=self.camera)
        return self.renderer.render()

    def projection(self) -> "Projection":
        """The pinhole of the last update_scene: what maps world points to this view's pixels."""
        # The scene holds a stereo pair of GL cameras; a mono render uses their average (mjr_render).
        left, right = self.renderer.scene.camera[0], self.renderer.scene.camera[1]
        gl = left
        mean = lambda a, b: 0.5 * (np.asarray(a, dtype=float) + np.asarray(b, dtype=float))  # noqa: E731
        return Projection(mean(left.pos, right.pos), mean(left.forward, right.forward), mean(left.up, right.up),
                          float(gl.frustum_near),
                          float(gl.frustum_bottom), float(gl.frustum_top), float(gl.frustum_center),
                          float(gl.frustum_width), self.width, self.height)


@dataclass
class Projection:
    """OpenGL's frustum of mjvGLCamera as a pinhole: pixel (u, v) with v down, centre of pixel
    (0, 0) at (0.5, 0.5)."""

    pos: np.ndarray
    forward: np.ndarray
    up: np.ndarray
    near: float
    bottom: float
    top: float
    center: float
    half_width: float
    width: int
    height: int

    def __post_init__(self):
        if not self.half_width > 0:  # MuJoCo leaves it 0 when the aspect ratio decides the width
            self.half_width = 0.5 * (self.top - self.bottom) * self.width / self.height
        self.right = np.cross(self.forward, self.up)

    def __call__(self, points: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Pixels (N, 2) of world points (N, 3), and a mask of those in front of the camera."""
        p = np.atleast_2d(np.asarray(points, dtype=float)) - self.pos
        depth = p @ self.forward
        front = depth > 1e-6
        d = np.where(front, depth, np.nan)
        x = self.near * (p @ self.right) / d
        y = self.near * (p @ self.up) / d
        u = (x - (self.center - self.half_width)) / (2 * self.half_width) * self.width
        v = (self.top - y) / (self.top - self.bottom) * self.height
        return np.column_stack([u, v]), front

    def pixels_per_metre(self, point: np.ndarray) -> float:
        """Image scale at a point's depth (for drawing sizes in metres)."""
        depth = float((np.asarray(point, dtype=float) - self.pos) @ self.forward)
        return self.near / max(depth, 1e-6) / (self.top - self.bottom) * self.height
