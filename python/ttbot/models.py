"""Models pushed to a running ttbot-rt over LCM, and its answers (README: *Pushing models*).

Each kind of model has its own message type (``msgs/<kind>_model_t.lcm``) and channel
(``TT_MODEL_<KIND>``, from ``ttbot._core.CHANNELS``). Every model message starts with the same
header — ``utime``, ``kind``, ``version``, ``checksum`` — and ttbot-rt answers every one on
``TT_MODEL_STATUS`` (``model_status_t``): accepted (swapped in, in use from the frame stamped
``utime``) or refused with the reason, the model in use unchanged::

    from ttbot import models
    status = models.push("racket_tracker", "config/racket_tracker.yaml", lcm_url)
    if not status.accepted:
        print(status.reason)

The checksum is the CRC-32 (``zlib.crc32``) of the payload's canonical bytes: every field after
``checksum`` in message order, int8 as one byte, int32 little-endian, doubles as little-endian
IEEE-754 binary64, arrays row-major (``cpp/wire/model_checksum.h``; computed here independently of the
C++ code, and tests/python/test_models.py holds the two against each other).

Versions must strictly increase per kind; the model ttbot-rt loads at start is version 0, and a
re-push of a version is refused as "not newer". :func:`push` stamps a new version from the wall
clock (microseconds since the epoch) unless given one.

Kinds: ``racket_tracker`` (its file: train-racket's YAML); ``gp``, the target predictor (its
file: a ``gp_target_model_t``'s LCM encoding, as ``ttbot.anticipation`` writes it; ttbot-rt loads
one at start from ``perception.target_model``); ``policy``, the learned reaction policy (its file:
a ``policy_model_t``'s LCM encoding, ``ttbot.anticipation.policy_model``; ttbot-rt loads one at
start from ``strike.policy_model`` with ``strike.policy: learned``); ``striking``, the striking-point
database (its file: a ``striking_model_t``'s LCM encoding, ``ttbot.striking.database``; ttbot-rt
loads one at start from ``strike.striking_model`` with ``strike.selector: learned``).
"""

from __future__ import annotations

import select
import struct
import time
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, Optional, Union

import numpy as np

from ttbot import msgs

STATUS_CHANNEL = "TT_MODEL_STATUS"


@dataclass(frozen=True)
class Status:
    """One TT_MODEL_STATUS message (``model_status_t``)."""
    utime: int
    kind: int
    version: int
    accepted: bool
    reason: str
    active_version: int

    @classmethod
    def decode(cls, data: bytes) -> "Status":
        m = msgs.model_status_t.decode(data)
        return cls(m.utime, m.kind, m.version, bool(m.accepted), m.reason, m.active_version)


class NoAnswer(TimeoutError):
    """ttbot-rt did not answer a push within the timeout (not running, another LCM URL, ...)."""


# --- canonical bytes and checksum -------------------------------------------------------------

def _le_int32(values) -> bytes:
    return b"".join(struct.pack("<i", int(v)) for v in values)


def _le_double(values) -> bytes:
    return b"".join(struct.pack("<d", float(v)) for v in values)


def racket_tracker_payload(m: "msgs.racket_tracker_model_t") -> bytes:
    """The canonical bytes of a racket_tracker_model_t's payload (the fields after checksum)."""
    return b"".join([
        _le_int32([m.n_bins]),
        _le_double(x for row in m.palette for x in row),
        _le_double(m.alpha),
        _le_double(m.beta),
        _le_int32([m.window_px, m.step_px, m.max_displacement_px]),
        _le_double([m.colour_threshold, m.confidence_radius_px]),
    ])


def _f8(values) -> bytes:
    return np.asarray(values, dtype="<f8").reshape(-1).tobytes()


def gp_payload(m: "msgs.gp_target_model_t") -> bytes:
    """The canonical bytes of a gp_target_model_t's payload (the fields after checksum)."""
    return b"".join([
        struct.pack("<b", m.feature_set),
        np.asarray([m.n_inputs, m.n_train, m.n_inducing, m.n_blocks, m.n_strokes], dtype="<i4").tobytes(),
        _f8(m.input_mean), _f8(m.input_scale), _f8(m.train_u),
        np.asarray(m.block_of, dtype="<i4").reshape(-1).tobytes(),
        _f8(m.block_scale), _f8(m.block_center), _f8(m.inducing_u), _f8(m.target_mean), _f8(m.train_y),
        _f8(m.length_scale), _f8(m.signal_var), _f8(m.noise_var), _f8([m.jitter]),
        np.asarray([m.n_var_bins], dtype="<i4").tobytes(), _f8([m.phase_bias]), _f8(m.phase_weights),
        _f8(m.var_bin_start), _f8(m.var_scale),
    ])


def policy_payload(m: "msgs.policy_model_t") -> bytes:
    """The canonical bytes of a policy_model_t's payload (the fields after checksum)."""
    return b"".join([
        np.asarray([m.n_state, m.n_centres, m.n_weights], dtype="<i4").tobytes(),
        np.asarray(m.state_index, dtype="<i4").reshape(-1).tobytes(),
        _f8(m.offset), _f8(m.scale), _f8(m.centres), _f8([m.sigma_s]), _f8(m.weights), _f8([m.epsilon]),
        struct.pack("<i", m.n_samples),
    ])


def striking_payload(m: "msgs.striking_model_t") -> bytes:
    """The canonical bytes of a striking_model_t's payload (the fields after checksum)."""
    return b"".join([
        np.asarray([m.capacity, m.n_entries, m.dim], dtype="<i4").tobytes(),
        _f8(m.positions), _f8(m.rewards), _f8(m.sigma_h_inv2), _f8([m.gamma]),
    ])


def checksum(payload: bytes) -> int:
    """CRC-32 (IEEE 802.3, as zlib) of canonical payload bytes, in [0, 2**32)."""
    return zlib.crc32(payload) & 0xFFFFFFFF


# --- kinds ------------------------------------------------------------------------------------

def _racket_tracker_message(model: dict) -> "msgs.racket_tracker_model_t":
    m = msgs.racket_tracker_model_t()
    m.kind = msgs.model_status_t.KIND_RACKET_TRACKER
    m.n_bins = len(model["palette"])
    m.palette = [[float(x) for x in c] for c in model["palette"]]
    m.alpha = [float(a) for a in model["alpha"]]
    m.beta = [float(b) for b in model["beta"]]
    m.window_px = int(model["window_px"])
    m.step_px = int(model["step_px"])
    m.max_displacement_px = int(model["max_displacement_px"])
    m.colour_threshold = float(model["colour_threshold"])
    m.confidence_radius_px = float(model["confidence_radius_px"])
    return m


def _load_racket_tracker(path: Path) -> dict:
    from ttbot import _core

    return _core.load_racket_tracker_model(str(path))  # the checks of a model file; ConfigError names the key


@dataclass(frozen=True)
class Kind:
    """How one kind of model goes on the wire."""
    name: str               #: as ``ttbot model push KIND`` names it
    type_name: str          #: its LCM type in ttbot.msgs
    kind: int               #: model_status_t.KIND_*
    message: Callable[[dict], object]  #: model dict -> message (header not yet stamped)
    payload: Callable[[object], bytes]  #: message -> canonical payload bytes
    load: Callable[[Path], dict]        #: model file -> model dict

    @property
    def channel(self) -> str:
        """The channel of its type in ttbot._core.CHANNELS (the one list of channels)."""
        from ttbot import _core

        names = [c for c, (t, _) in _core.CHANNELS.items() if t == self.type_name]
        if len(names) != 1:
            raise KeyError(f"{self.type_name} is on {len(names)} channels of _core.CHANNELS, expected 1")
        return names[0]


def _encoded_file_kind(name: str, msg_type, kind_value: int, payload: Callable[[object], bytes]) -> Kind:
    """A kind whose file is its message's LCM encoding (gp, policy): the model dict holds the
    decoded message; ttbot-rt checks the rest when it arrives."""
    def message(model: dict):
        m = msg_type.decode(model["message"].encode())  # a copy: the header is stamped on it
        m.kind = kind_value
        return m

    def load(path: Path) -> dict:
        data = Path(path).read_bytes()
        try:
            return {"message": msg_type.decode(data)}
        except (ValueError, struct.error) as e:
            raise ValueError(f"{path}: not an encoded {msg_type.__name__} ({e})") from None

    return Kind(name, msg_type.__name__, kind_value, message, payload, load)


#: The kinds ttbot-rt accepts (cpp/rt/live_models.cc registers the same ones).
KINDS: Dict[str, Kind] = {
    "racket_tracker": Kind("racket_tracker", "racket_tracker_model_t", msgs.model_status_t.KIND_RACKET_TRACKER,
                           _racket_tracker_message, racket_tracker_payload, _load_racket_tracker),
    "gp": _encoded_file_kind("gp", msgs.gp_target_model_t, msgs.model_status_t.KIND_GP, gp_payload),
    "policy": _encoded_file_kind("policy", msgs.policy_model_t, msgs.model_status_t.KIND_POLICY, policy_payload),
    "striking": _encoded_file_kind("striking", msgs.striking_model_t, msgs.model_status_t.KIND_STRIKING,
                                   striking_payload),
}


def kind(name: str) -> Kind:
    try:
        return KINDS[name]
    except KeyError:
        raise KeyError(f"unknown model kind {name!r}; known: {', '.join(sorted(KINDS))}") from None


def new_version() -> int:
    """A version newer than any stamped earlier on this machine: wall-clock microseconds."""
    return time.time_ns() // 1000


def message(kind_name: str, model: Union[dict, str, Path], version: Optional[int] = None,
            utime: Optional[int] = None):
    """The model's message with its header stamped: kind, version (default :func:`new_version`),
    checksum of its payload, utime (default now). `model`: a dict, or a model file."""
    k = kind(kind_name)
    if not isinstance(model, dict):
        model = k.load(Path(model))
    m = k.message(model)
    m.version = new_version() if version is None else int(version)
    m.utime = time.time_ns() // 1000 if utime is None else int(utime)
    m.checksum = checksum(k.payload(m))
    return m


def encode(kind_name: str, model: Union[dict, str, Path], version: Optional[int] = None,
           utime: Optional[int] = None) -> bytes:
    """The encoded message (what :func:`push` publishes)."""
    return message(kind_name, model, version, utime).encode()


class StatusListener:
    """Collects TT_MODEL_STATUS on an LCM instance from its creation on (create it before
    publishing: LCM drops what arrives before a subscription)::

        with models.StatusListener(lc) as answers:
            auth.publish(lc, channel, data)
            status = answers.wait(kind, version)
    """

    def __init__(self, lc):
        self._lc = lc
        self.statuses = []  #: every status received, in order
        self._sub = lc.subscribe(STATUS_CHANNEL, lambda _c, data: self.statuses.append(Status.decode(data)))

    def __enter__(self) -> "StatusListener":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._sub is not None:
            self._lc.unsubscribe(self._sub)
            self._sub = None

    def wait(self, kind_value: int, version: int, timeout: float = 5.0) -> Status:
        """The status about (kind, version); raises NoAnswer after `timeout` seconds."""
        deadline = time.monotonic() + timeout
        while True:
            for s in self.statuses:
                if s.kind == kind_value and s.version == version:
                    return s
            left = deadline - time.monotonic()
            if left <= 0:
                raise NoAnswer(f"no answer on {STATUS_CHANNEL} about kind {kind_value} version {version} "
                               f"within {timeout:g} s (is ttbot-rt running on this LCM URL?)")
            ready, _, _ = select.select([self._lc.fileno()], [], [], min(left, 0.1))
            if ready:
                self._lc.handle()


def push_bytes(kind_name: str, data: bytes, version: int, lcm_url: str, timeout: float = 5.0) -> Status:
    """Publishes an encoded model message (any bytes: tests push malformed ones) on the kind's
    channel, signed (ttbot.auth), and waits for ttbot-rt's answer about `version`."""
    import lcm

    from ttbot import auth

    k = kind(kind_name)
    lc = lcm.LCM(lcm_url)
    with StatusListener(lc) as answers:
        auth.publish(lc, k.channel, data)
        return answers.wait(k.kind, version, timeout)


def push(kind_name: str, model: Union[dict, str, Path], lcm_url: str, version: Optional[int] = None,
         timeout: float = 5.0) -> Status:
    """Pushes a model (dict or file) to ttbot-rt and returns its answer (accepted or refused,
    with the reason); raises NoAnswer if none comes within `timeout` seconds."""
    m = message(kind_name, model, version)
    return push_bytes(kind_name, m.encode(), m.version, lcm_url, timeout)
