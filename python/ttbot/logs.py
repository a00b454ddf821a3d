"""Reading LCM event logs (lcm-logger format, also what ``ttbot-rt --log`` writes).

- :func:`read_channel` decodes one channel with its ttbot.msgs type (the channel -> type map
  is ``ttbot._core.CHANNELS``, the one list in cpp/wire/channels.h) into NumPy arrays, one per
  field, stacked over messages: ``pos`` of N ``ball_truth_t`` becomes shape ``(N, 3)``. The log's
  receive time of each event is added as ``log_utime``.
- :func:`log_info` counts events per channel without decoding them.

A log that ends in the middle of an event (a recorder killed mid-write) or holds a corrupt
header raises :class:`LogCorruptError` naming the file and the byte offset of the first bad
event. With ``strict=False`` the events before it are kept, and a warning says what was lost.
"""

from __future__ import annotations

import struct
import warnings
from pathlib import Path
from typing import Dict, Iterable, Iterator, Optional, Tuple, Union

import lcm
import numpy as np

PathLike = Union[str, Path]

_SYNC = 0xEDA1DA01
_HEADER = struct.Struct(">IqqII")  # sync, event number, utime, channel length, data length


class LogCorruptError(ValueError):
    """A log that cannot be read to its end; ``offset`` is where the first bad event starts."""

    def __init__(self, path: PathLike, offset: int, reason: str):
        self.path, self.offset, self.reason = str(path), offset, reason
        super().__init__(f"{path}: byte offset {offset}: {reason}")


def _describe_bad_event(path: PathLike, offset: int, size: int) -> Tuple[int, str]:
    """Where and why reading stopped at `offset`; the C reader only says 'no more events'.

    lcm's reader also drops a complete event when the bytes after it are not a sync word, so
    when the event at `offset` is intact the fault is the header that follows it.
    """
    with open(path, "rb") as f:
        f.seek(offset)
        head = f.read(_HEADER.size)
        if len(head) >= 4 and struct.unpack(">I", head[:4])[0] != _SYNC:
            what = "not an LCM event log" if offset == 0 else "corrupt event"
            return offset, f"{what}: no sync word 0x{_SYNC:08X} (found 0x{head[:4].hex().upper()})"
        if len(head) < _HEADER.size:
            return offset, f"truncated event header ({size - offset} of {_HEADER.size} bytes)"
        _, _, _, chan_len, data_len = _HEADER.unpack(head)
        need = _HEADER.size + chan_len + data_len
        if need > size - offset:
            return offset, (f"truncated event: needs {need} bytes (channel {chan_len}, "
                            f"data {data_len}), file has {size - offset} left")
        f.seek(offset + need)
        nxt = f.read(4)
    if len(nxt) == 4 and struct.unpack(">I", nxt)[0] != _SYNC:
        return offset + need, (f"corrupt event: no sync word 0x{_SYNC:08X} (found "
                               f"0x{nxt.hex().upper()}); lcm also dropped the intact event at "
                               f"offset {offset} before it")
    return offset, f"corrupt event header (channel length {chan_len}, data length {data_len})"


def iter_events(path: PathLike, strict: bool = True) -> Iterator[Tuple[int, lcm.Event]]:
    """Yields ``(byte offset, event)`` for every event of the log, in file order.

    Raises FileNotFoundError for a missing file and LogCorruptError at a truncated or corrupt
    event (after yielding every good event before it); with ``strict=False`` warns instead.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such LCM log")
    log = lcm.EventLog(str(path), "r")
    try:
        size = log.size()
        end = 0  # end of the last good event = where the next one must start
        while True:
            event = log.read_next_event()
            if event is None:
                break
            # lcm's reader silently skips bytes until it finds a sync word; that is a loss too.
            start = log.tell() - _HEADER.size - len(event.channel.encode()) - len(event.data)
            if start != end:
                _fail(path, end, f"{start - end} bytes of garbage before the next event", strict)
            end = log.tell()
            yield start, event
        if end != size:
            _fail(path, *_describe_bad_event(path, end, size), strict)
    finally:
        log.close()


def _fail(path: Path, offset: int, reason: str, strict: bool) -> None:
    err = LogCorruptError(path, offset, reason)
    if strict:
        raise err
    warnings.warn(f"{err}; keeping the readable events", stacklevel=3)


# --- decoding ----------------------------------------------------------------------------

def channel_types() -> Dict[str, str]:
    """Channel name -> ttbot.msgs type name, from the C++ channel list."""
    from ttbot import _core  # late: reading a log's info needs no extension

    return {name: info[0] for name, info in _core.CHANNELS.items()}


def message_class(type_name: str):
    """The generated Python class ``ttbot.msgs.<type_name>``."""
    from ttbot import msgs

    try:
        return getattr(msgs, type_name)
    except AttributeError:
        raise KeyError(f"no LCM type ttbot_msgs.{type_name} in ttbot.msgs") from None


def _field_layout(cls) -> Dict[str, Optional[tuple]]:
    """Per field: the fixed shape of one message's value, or None for a variable-length array.

    lcm-gen initialises a fixed array to its full size and a variable-length one to [], so a
    default instance tells them apart (older lcm-gen has no ``__dimensions__``).
    """
    default = cls()
    layout = {}
    for name in cls.__slots__:
        value = getattr(default, name)
        if isinstance(value, (list, tuple)):
            layout[name] = np.shape(value) if len(value) else None
        else:
            layout[name] = ()
    return layout


def _stack(values: list, shape: Optional[tuple], default) -> np.ndarray:
    if shape is None:  # ragged: one array per message
        out = np.empty(len(values), dtype=object)
        for i, v in enumerate(values):
            out[i] = np.asarray(v)
        return out
    if not values:  # keep the field's dtype and shape even for an empty channel
        return np.empty((0,) + shape, dtype=np.asarray(default).dtype)
    return np.asarray(values)


def read_channel(path: PathLike, channel: str, msg_type: Optional[str] = None,
                 strict: bool = True) -> Dict[str, np.ndarray]:
    """Decodes every message of `channel` into ``{field: array}`` plus ``log_utime`` (int64).

    Fixed-size fields stack to ``(N, *shape)`` (``pos`` -> ``(N, 3)``, scalars -> ``(N,)``);
    variable-length arrays (e.g. ``ball_detections_t.u``) become an object array of N 1-D
    arrays (``np.stack`` them when the lengths agree). `msg_type` overrides the channel list.
    Raises KeyError for a channel with no known type, LogCorruptError for a bad log or a
    message that does not decode as the channel's type (fingerprint mismatch); with
    ``strict=False`` both warn and the readable messages are returned.
    """
    return read_channels(path, [channel], {channel: msg_type} if msg_type else None, strict)[channel]


def read_channels(path: PathLike, channels: Iterable[str], msg_types: Optional[Dict[str, str]] = None,
                  strict: bool = True) -> Dict[str, Dict[str, np.ndarray]]:
    """:func:`read_channel` for several channels in one pass over the log: ``{channel: columns}``
    (a channel without events gets empty columns of its type)."""
    types = channel_types()
    types.update(msg_types or {})
    wanted = {}
    for channel in channels:
        if channel not in types:
            raise KeyError(f"{channel}: not a ttbot channel (known: {', '.join(sorted(types))}); "
                           f"pass msg_type to decode it")
        cls = message_class(types[channel])
        wanted[channel] = (cls, _field_layout(cls), types[channel])

    columns = {c: ({name: [] for name in layout}, []) for c, (_, layout, _) in wanted.items()}
    for offset, event in iter_events(path, strict=strict):
        w = wanted.get(event.channel)
        if w is None:
            continue
        cls, layout, type_name = w
        try:
            msg = cls.decode(event.data)
        except (ValueError, struct.error) as e:
            _fail(Path(path), offset, f"event {event.eventnum} on {event.channel} does not decode as "
                  f"ttbot_msgs.{type_name}: {e}", strict)
            continue
        fields, log_utime = columns[event.channel]
        for name in layout:
            fields[name].append(getattr(msg, name))
        log_utime.append(event.timestamp)

    out = {}
    for channel, (cls, layout, _) in wanted.items():
        fields, log_utime = columns[channel]
        default = cls()
        out[channel] = {name: _stack(fields[name], layout[name], getattr(default, name)) for name in layout}
        out[channel]["log_utime"] = np.asarray(log_utime, dtype=np.int64)
    return out


def log_info(path: PathLike, strict: bool = True) -> dict:
    """Per channel: type, count, rate, first/last log utime; plus the log's span and total.

    Rates use the log's receive times: ``(count - 1) / (last - first)`` in Hz (None below two
    messages). The result is JSON-serialisable. With ``strict=False`` a bad tail is reported
    under ``"error"`` instead of raised, and the counts cover the events before it.
    """
    try:
        types = channel_types()
    except ImportError:  # counting needs no types; show them when the extension is there
        types = {}
    channels: Dict[str, dict] = {}
    error = None
    try:
        for _, event in iter_events(path, strict=True):
            c = channels.get(event.channel)
            if c is None:
                c = channels[event.channel] = {"type": types.get(event.channel), "count": 0,
                                               "first_utime": event.timestamp}
            c["count"] += 1
            c["last_utime"] = event.timestamp
    except LogCorruptError as e:
        if strict:
            raise
        error = str(e)  # the counts so far are the readable part

    for c in channels.values():
        span = (c["last_utime"] - c["first_utime"]) * 1e-6
        c["rate_hz"] = (c["count"] - 1) / span if c["count"] > 1 and span > 0 else None
    first = min((c["first_utime"] for c in channels.values()), default=None)
    last = max((c["last_utime"] for c in channels.values()), default=None)
    return {
        "path": str(path),
        "size_bytes": Path(path).stat().st_size,
        "total": sum(c["count"] for c in channels.values()),
        "first_utime": first,
        "last_utime": last,
        "span_s": (last - first) * 1e-6 if first is not None else 0.0,
        "channels": dict(sorted(channels.items())),
        "error": error,
    }


def format_info(info: dict) -> str:
    """A human-readable table of :func:`log_info`'s result."""
    lines = [f"{info['path']}: {info['total']} events over {info['span_s']:.3f} s "
             f"({info['size_bytes']} bytes)"]
    width = max([len(n) for n in info["channels"]] + [7])
    lines.append(f"  {'channel':<{width}}  {'type':<18} {'count':>8} {'rate [Hz]':>10}")
    for name, c in info["channels"].items():
        rate = f"{c['rate_hz']:.1f}" if c["rate_hz"] is not None else "-"
        lines.append(f"  {name:<{width}}  {c['type'] or '?':<18} {c['count']:>8} {rate:>10}")
    if info.get("error"):
        lines.append(f"  ERROR: {info['error']}")
    return "\n".join(lines)
