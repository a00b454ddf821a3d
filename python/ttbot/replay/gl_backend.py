"""Which OpenGL backend the PyPI ``mujoco`` package renders with, headless.

The package picks its GL context from ``MUJOCO_GL`` once, when it is first imported, so a
backend is tried in a child process (a failed EGL or OSMesa initialisation can also leave a
process in a bad state) and the first that makes a context and renders is set before
``mujoco`` is imported here. EGL first (Mesa's EGL works on a machine without a display),
OSMesa (``libosmesa6``) as the fallback. A user's own ``MUJOCO_GL`` is tried alone.
"""

from __future__ import annotations

import os
import subprocess
import sys
from typing import List, Optional, Tuple

BACKENDS = ("egl", "osmesa")

_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\"0.1\"/></worldbody></mujoco>')\n"
    "r = mujoco.Renderer(m, 16, 16)\n"
    "d = mujoco.MjData(m)\n"
    "r.update_scene(d)\n"
    "r.render()\n"
)

_chosen: Optional[str] = None


class NoGlBackendError(RuntimeError):
    pass


def _variables(backend: str) -> dict:
    # mujoco's EGL and OSMesa contexts go through PyOpenGL, which must be told the same platform.
    v = {"MUJOCO_GL": backend}
    if backend in ("egl", "osmesa"):
        v["PYOPENGL_PLATFORM"] = backend
    return v


def _probe(backend: str) -> Tuple[bool, str]:
    env = dict(os.environ, **_variables(backend))
    try:
        r = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        return False, "timed out"
    if r.returncode == 0:
        return True, ""
    last = [line for line in r.stderr.strip().splitlines() if line.strip()]
    return False, last[-1] if last else f"exit {r.returncode}"


def choose(candidates: Optional[List[str]] = None) -> str:
    """Sets ``MUJOCO_GL`` (and PyOpenGL's platform) to the first backend that renders and returns
    it. Raises NoGlBackendError with one line naming every backend tried and why it failed."""
    global _chosen
    if _chosen is not None:
        return _chosen
    if "mujoco" in sys.modules:  # its GL context is fixed already: nothing else can be chosen now
        gl = os.environ.get("MUJOCO_GL") or ("glfw" if os.environ.get("DISPLAY") else None)
        if gl is None:
            raise NoGlBackendError("mujoco was imported before ttbot chose a GL backend, with MUJOCO_GL unset and no "
                                   "display (GLFW cannot render); set MUJOCO_GL=egl (or osmesa) before importing "
                                   "mujoco, or use ttbot.replay before importing it")
        _chosen = gl
        return _chosen
    user = os.environ.get("MUJOCO_GL")
    tried = []
    for backend in candidates or ([user] if user else list(BACKENDS)):
        ok, why = _probe(backend)
        if ok:
            os.environ.update(_variables(backend))
            _chosen = backend
            return backend
        tried.append(f"{backend} ({why})")
    raise NoGlBackendError("no OpenGL backend for MuJoCo's offscreen renderer works; tried " + "; ".join(tried)
                           + " (install libegl1 and libgl1-mesa-dri for EGL, or libosmesa6 for OSMesa)")
