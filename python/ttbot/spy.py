"""``ttbot spy``: lcm-spy with ttbot's message types, so every channel decodes.

Java is called directly rather than through an ``lcm-spy`` script: Debian's /usr/bin/lcm-spy
passes ``-Xincgc``, which Java >= 10 rejects, and neither script knows ttbot_msgs.jar.
Classpath: lcm.jar (the PyPI lcm wheel's, else the system's), ttbot_msgs.jar, and jchart2d with
its two dependencies when found (lcm.jar does not bundle them; without them the channel list
works but opening a message viewer fails with NoClassDefFoundError).

lcm-spy is a Swing window: it cannot start without a display (java.awt.HeadlessException),
so :func:`run_spy` refuses early when neither DISPLAY nor WAYLAND_DISPLAY is set.
"""

from __future__ import annotations

import logging
import os
import shlex
import shutil
import subprocess
from typing import List, Optional

from ttbot import netns, paths

logger = logging.getLogger(__name__)

#: lcm-spy's own JVM options (those of the PyPI lcm-spy script), minus the Debian -Xincgc.
JVM_OPTIONS = ["-Djava.net.preferIPv4Stack=true", "-Xmx128m", "-Xms64m", "-ea"]


def classpath() -> List[str]:
    return [str(paths.lcm_jar()), str(paths.msgs_jar())] + [str(j) for j in paths.spy_extra_jars()]


def spy_command(lcm_url: str = netns.UDPM_URL, namespace: Optional[str] = None) -> List[str]:
    """The java command line of lcm-spy; inside `namespace` (a running netns) when given."""
    if lcm_url.startswith("memq://"):
        raise ValueError("memq:// is in-process only; lcm-spy needs a udpm:// URL "
                         "(ttbot run --netns, then ttbot spy --netns NAME)")
    java = shutil.which("java") or "java"
    cmd = [java, *JVM_OPTIONS, "-cp", ":".join(classpath()), "lcm.spy.Spy",
           f"--lcm-url={lcm_url}"]
    return netns.Namespace(namespace).command(cmd) if namespace else cmd


def run_spy(lcm_url: str = netns.UDPM_URL, namespace: Optional[str] = None,
            print_command: bool = False) -> int:
    """Starts lcm-spy (blocks until its window closes) or prints its command line."""
    cmd = spy_command(lcm_url, namespace)
    if print_command:
        print(shlex.join(cmd))
        return 0
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        logger.error("ttbot spy: lcm-spy is a Swing GUI and needs a display, but DISPLAY is not set. "
                     "Use ssh -X, xvfb-run, or --print-command to run it elsewhere.")
        return 2
    if shutil.which("java") is None:
        logger.error("ttbot spy: `java` not found (install a JRE, e.g. default-jre)")
        return 2
    if namespace and not netns.exists(namespace):
        logger.error("ttbot spy: no network namespace %s (see `ip netns list`)", namespace)
        return 2
    return subprocess.run(cmd).returncode
