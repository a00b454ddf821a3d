"""Progress bars of the long jobs (tqdm, on stderr).

A bar shows only when stderr is a terminal and progress has not been turned off (``ttbot
--no-progress``, :func:`set_enabled`), so logs, pipes and tests see plain log lines only.
"""

from __future__ import annotations

import sys
from typing import Optional

from tqdm import tqdm

# No monitor thread: sweeps fork worker processes, and a fork should not copy a running thread.
tqdm.monitor_interval = 0

_enabled = True


def set_enabled(on: bool) -> None:
    global _enabled
    _enabled = on


def enabled() -> bool:
    return _enabled and sys.stderr.isatty()


def bar(total: Optional[int], desc: Optional[str], unit: str = "run") -> tqdm:
    """A bar of `total` steps named `desc`; a silent no-op object when progress is off or `desc`
    is None. Use it as a context manager so an interrupted job clears its bar before the error
    is reported."""
    # leave=False: a finished bar clears its line; the log line that follows says what was done.
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False, dynamic_ncols=True,
                disable=desc is None or not enabled())
