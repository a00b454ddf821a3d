"""Where ttbot's installed files are: the ttbot-rt and ttbot-bench binaries, the default config,
the Java jars.

Two layouts are supported, and every function looks in this order:

1. an installed package (``pip install .``): ``ttbot-rt`` in the environment's ``bin/``,
   data under the package (``ttbot/config/default.yaml``, ``ttbot/share/ttbot_msgs.jar``);
2. a development tree (``PYTHONPATH=python:build-X/py``): the build directory that the imported
   extension ``ttbot._core`` comes from (so binary, jar and extension match), then any
   ``build*/`` or ``build*/*/`` CMake build directory of the repository, newest first.

``find_*`` functions return ``None`` when nothing is found; the plain ones raise
``FileNotFoundError`` listing every place they looked.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import os
import shutil
import sys
from pathlib import Path
from typing import Iterable, List, Optional

import ttbot

#: Environment variables that override the lookup of the ttbot-rt and ttbot-bench binaries.
TTBOT_RT_ENV = "TTBOT_RT"
TTBOT_BENCH_ENV = "TTBOT_BENCH"

_REPO_ROOT = Path(__file__).resolve().parents[2]  # python/ttbot/paths.py -> repository


def _package_dirs() -> List[Path]:
    # ttbot.__path__ spans python/ttbot and build*/py/ttbot in a development tree.
    return [Path(p) for p in ttbot.__path__]


def _core_build_dir() -> Optional[Path]:
    """The CMake build directory holding the imported ttbot._core, if it is a build tree."""
    spec = importlib.util.find_spec("ttbot._core")
    if spec is None or not spec.origin:
        return None
    build = Path(spec.origin).resolve().parents[2]  # <build>/py/ttbot/_core*.so
    return build if (build / "CMakeCache.txt").is_file() else None


def _build_dirs() -> List[Path]:
    """Build directories, the one of the imported extension first, then build*/ newest first."""
    dirs = []
    core = _core_build_dir()
    if core is not None:
        dirs.append(core)
    # Only a source checkout has build trees (build-dev/, build/pip/ of `make`, ...).
    others = []
    if (_REPO_ROOT / "msgs").is_dir():
        others = [c.parent for pattern in ("build*/CMakeCache.txt", "build*/*/CMakeCache.txt")
                  for c in _REPO_ROOT.glob(pattern)]
    others.sort(key=lambda d: d.stat().st_mtime, reverse=True)
    dirs += [d.resolve() for d in others if d.resolve() not in dirs]
    return dirs


def _first(candidates: Iterable[Path], ok=Path.is_file) -> Optional[Path]:
    for c in candidates:
        if ok(c):
            return c
    return None


def _executable(p: Path) -> bool:
    return p.is_file() and os.access(p, os.X_OK)


def _not_found(what: str, looked: Iterable[Path], hint: str = "") -> FileNotFoundError:
    places = "\n  ".join(str(p) for p in looked)
    return FileNotFoundError(f"{what} not found; looked in:\n  {places}" + (f"\n{hint}" if hint else ""))


# --- the binaries: ttbot-rt, ttbot-bench -----------------------------------------------------

def _binary_candidates(name: str) -> List[Path]:
    cands = [Path(sys.executable).parent / name]  # the venv's bin/
    which = shutil.which(name)
    if which:
        cands.append(Path(which))
    cands += [b / "cpp" / name for b in _build_dirs()]
    # Inside a development tree the binary that matches the imported extension wins over an
    # older installed one, so a rebuilt tree is what runs.
    core = _core_build_dir()
    if core is not None:
        cands.insert(0, core / "cpp" / name)
    return cands


def _find_binary(name: str, env_var: str) -> Optional[Path]:
    env = os.environ.get(env_var)
    if env:
        if not _executable(Path(env)):
            raise FileNotFoundError(f"${env_var}={env} is not an executable file")
        return Path(env)
    return _first(_binary_candidates(name), _executable)


def _binary(name: str, env_var: str) -> Path:
    found = _find_binary(name, env_var)
    if found is None:
        raise _not_found(name, _binary_candidates(name),
                         f"build it (cmake --build build-dev) or set ${env_var}")
    return found


def find_ttbot_rt() -> Optional[Path]:
    """The ttbot-rt binary, or None. ``$TTBOT_RT`` overrides (and must then exist)."""
    return _find_binary("ttbot-rt", TTBOT_RT_ENV)


def ttbot_rt() -> Path:
    """The ttbot-rt binary; raises FileNotFoundError naming where it looked."""
    return _binary("ttbot-rt", TTBOT_RT_ENV)


def find_ttbot_bench() -> Optional[Path]:
    """The ttbot-bench binary, or None. ``$TTBOT_BENCH`` overrides (and must then exist)."""
    return _find_binary("ttbot-bench", TTBOT_BENCH_ENV)


def ttbot_bench() -> Path:
    """The ttbot-bench binary (benchmarks of the realtime core); raises FileNotFoundError."""
    return _binary("ttbot-bench", TTBOT_BENCH_ENV)


# --- the default config -------------------------------------------------------------------

def _default_config_candidates() -> List[Path]:
    return [d / "config" / "default.yaml" for d in _package_dirs()]


def find_default_config() -> Optional[Path]:
    return _first(_default_config_candidates())


def default_config() -> Path:
    """The config ttbot-rt runs with unless told otherwise (``ttbot/config/default.yaml``)."""
    found = find_default_config()
    if found is None:
        raise _not_found("default config ttbot/config/default.yaml", _default_config_candidates())
    return found


# --- Java jars (for lcm-spy) ------------------------------------------------------------

def _msgs_jar_candidates() -> List[Path]:
    return ([d / "share" / "ttbot_msgs.jar" for d in _package_dirs()]
            + [b / "generated" / "ttbot_msgs.jar" for b in _build_dirs()])


def find_msgs_jar() -> Optional[Path]:
    return _first(_msgs_jar_candidates())


def msgs_jar() -> Path:
    """``ttbot_msgs.jar``: the Java message classes that let lcm-spy decode ttbot messages."""
    found = find_msgs_jar()
    if found is None:
        raise _not_found("ttbot_msgs.jar", _msgs_jar_candidates(),
                         "it is built only when CMake finds a JDK and lcm.jar")
    return found


_SYSTEM_JAVA_DIRS = [Path("/usr/share/java"), Path("/usr/local/share/java")]


def _lcm_java_dir() -> Optional[Path]:
    """``share/java`` of the PyPI ``lcm`` wheel (next to, not inside, the lcm package)."""
    try:
        files = importlib.metadata.files("lcm") or []
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in files:
        if f.name == "lcm.jar" and f.parent.name == "java":
            return Path(f.locate()).resolve().parent
    return None


def _lcm_jar_candidates() -> List[Path]:
    pypi = _lcm_java_dir()
    return ([pypi / "lcm.jar"] if pypi else []) + [d / "lcm.jar" for d in _SYSTEM_JAVA_DIRS]


def find_lcm_jar() -> Optional[Path]:
    return _first(_lcm_jar_candidates())


def lcm_jar() -> Path:
    """``lcm.jar``: the PyPI lcm wheel's copy first (it matches the Python lcm), else the system's."""
    found = find_lcm_jar()
    if found is None:
        raise _not_found("lcm.jar", _lcm_jar_candidates(), "install lcm (pip install lcm)")
    return found


#: Jars lcm.spy.Spy needs beyond lcm.jar to open a message viewer: jchart2d draws the
#: per-field plots and needs xmlgraphics-commons and jide-oss. The PyPI lcm wheel ships all three.
_SPY_EXTRA_JARS = [
    ("jchart2d-3.2.2.jar", "jchart2d.jar"),
    ("xmlgraphics-commons-1.3.1.jar", "xmlgraphics-commons.jar"),
    ("jide-oss-2.9.7.jar", "jide-oss.jar"),
]


def spy_extra_jars() -> List[Path]:
    """Those of jchart2d and its dependencies that exist, next to lcm.jar first."""
    dirs = []
    jar = find_lcm_jar()
    if jar is not None:
        dirs.append(jar.parent)
    dirs += [d for d in _SYSTEM_JAVA_DIRS if d not in dirs]
    found = []
    for names in _SPY_EXTRA_JARS:
        hit = _first(d / n for d in dirs for n in names)
        if hit is not None:
            found.append(hit)
    return found
