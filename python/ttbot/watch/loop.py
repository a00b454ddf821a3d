"""The LCM side of ``ttbot watch``: subscribe, decode, feed the state, redraw at a fixed rate.

Two threads: a receiver drains LCM (``handle_timeout``) and queues the raw messages; the main
thread, at the refresh rate, decodes what was queued into the state and redraws (rich's own
refresh thread is not used: ``auto_refresh=False``). The state is touched by the main thread only.
"""

from __future__ import annotations

import os
import queue
import threading
import time
from dataclasses import dataclass
from typing import Optional

from ttbot import msgs, netns
from ttbot.watch import view
from ttbot.watch.state import CHANNELS, WatchState


#: The socket receive buffer asked for on a udpm URL that names none. One udpm socket receives
#: every channel's datagrams (~7000/s on the fast clock), and the kernel's default 208 KB holds
#: ~20 ms of them: one late wake-up of this process and strokes are lost. The kernel caps the
#: request at net.core.rmem_max.


@dataclass
class WatchOptions:
    lcm_url: str = netns.UDPM_URL
    netns: Optional[str] = None  # join this namespace (`ip netns list`) before opening LCM
    duration: Optional[float] = None  # [s] of wall time; None: until Ctrl-C
    once: bool = False  # print one frame at the end instead of a live view
    refresh_hz: float = 4.0
    stale_after_s: float = 3.0


def open_lcm(url: str):
    """lcm.LCM(url), with a usable error: liblcm itself only prints why to stderr."""
    import lcm

    if url.startswith("memq://"):
        raise ValueError("memq:// is in-process only; watch ttbot-rt over udpm:// "
                         f"(e.g. {netns.UDPM_URL}, with ttbot run --netns and ttbot watch --netns NAME) "
                         "or replay a log with file:///path/to.lcmlog?speed=1")
    try:
        return lcm.LCM(netns.with_receive_buffer(url))
    except RuntimeError as e:
        raise ValueError(f"cannot open LCM URL {url!r} ({e}; liblcm's reason is on the line above). "
                         f"Expected e.g. {netns.UDPM_URL} or file:///path/to.lcmlog?speed=1") from None


def decoders() -> dict:
    """channel -> the msgs class of its type, from ttbot._core.CHANNELS (the one channel list)."""
    from ttbot import _core

    missing = [c for c in CHANNELS if c not in _core.CHANNELS]
    if missing:
        raise RuntimeError(f"ttbot watch: channels {missing} are not in ttbot._core.CHANNELS")
    return {c: getattr(msgs, _core.CHANNELS[c][0]) for c in CHANNELS}


def feed(state: WatchState, types: dict, channel: str, data: bytes, now: float) -> None:
    """Decodes one message of `channel` and feeds it to `state`; a foreign or truncated message
    is counted, never fatal."""
    try:
        msg = types[channel].decode(data)
    except Exception:
        state.on_undecodable(channel, now)
        return
    state.on_message(channel, msg, now)


class Receiver:
    """LCM on its own thread, so that the socket is drained while the main thread draws: at the
    fast clock's rate (~7000 datagrams/s, one socket sees every channel) a frame takes longer than
    the socket's buffer lasts, and the kernel would drop messages, strokes among them. The thread
    only queues (channel, bytes, time received); decoding and the state stay on the main thread."""

    def __init__(self, lc):
        self._lc = lc
        self.messages: "queue.SimpleQueue" = queue.SimpleQueue()
        self.ended = threading.Event()  # a file:// log has been read to its end
        self._stop = threading.Event()
        for c in CHANNELS:
            lc.subscribe(c, lambda channel, data: self.messages.put((channel, data, time.monotonic())))
        self._thread = threading.Thread(target=self._run, name="ttbot-watch-lcm", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self._lc.handle_timeout(100)  # releases the GIL while it waits
            except OSError:  # the file provider at the end of its log (udpm does not raise here)
                self.ended.set()
                return

    def drain(self, state: WatchState, types: dict) -> None:
        """Feeds every message received so far into `state`."""
        while True:
            try:
                channel, data, now = self.messages.get_nowait()
            except queue.Empty:
                return
            feed(state, types, channel, data, now)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)


def watch(opts: WatchOptions, console=None) -> int:
    """Runs the dashboard until `opts.duration` has passed or Ctrl-C (both exit 0)."""
    from rich.console import Console
    from rich.live import Live

    if opts.refresh_hz <= 0:
        raise ValueError(f"--refresh must be > 0 (got {opts.refresh_hz})")
    if opts.netns:
        netns.enter(opts.netns)  # before any socket and any thread
    types = decoders()
    lc = open_lcm(opts.lcm_url)
    state = WatchState()
    console = console or Console()
    start = time.monotonic()
    end = start + opts.duration if opts.duration is not None else float("inf")
    receiver = Receiver(lc)

    def frame():
        receiver.drain(state, types)
        return view.render(state, time.monotonic(), opts.lcm_url, opts.stale_after_s, receiver.ended.is_set())

    try:
        if opts.once:
            receiver.ended.wait(opts.duration if opts.duration is not None else 2.0)  # a log may end sooner
            console.print(frame())
            return 0
        period = 1.0 / opts.refresh_hz
        with Live(frame(), console=console, auto_refresh=False, redirect_stderr=False) as live:
            while time.monotonic() < end:
                time.sleep(max(0.0, min(period, end - time.monotonic())))
                live.update(frame(), refresh=True)
    except KeyboardInterrupt:
        pass  # Ctrl-C is how a dashboard is closed: not an error
    finally:
        receiver.stop()
    return 0
