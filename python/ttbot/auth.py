"""Who may command the robot (README: *Who may command the robot*): the signature every ``ttbot``
tool puts on what it sends ttbot-rt on ``TT_CONTROL`` and the model channels, and the key file.

A signed message is the message's LCM encoding followed by a trailer, so its type and
fingerprint stay those of its ``.lcm`` file (``cpp/wire/message_auth.h`` verifies it)::

    encoding | b"TTA1" | counter (u64 little-endian) | HMAC-SHA256(key, channel | 0x00 | counter | encoding)

The counter is the wall clock at signing in nanoseconds (strictly increasing within a process);
ttbot-rt refuses a counter not above the last it accepted on the channel (a replay) or older than
its own start minus ``security.counter_slack_s``.

The key is 32 random bytes, written as 64 hex digits to a file of mode 0600 (``ttbot key init``,
:func:`init_key`). Its path: ``$TTBOT_KEY_FILE`` if set, else ``~/.config/ttbot/key``
(ttbot-rt's default ``security.key_file``). :func:`publish` is the one way the tools send to
ttbot-rt: it signs with the key, or, without a key file, sends unsigned and says so once on
stderr (ttbot-rt then refuses what its ``security`` section wants signed).
"""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
import stat
import struct
import sys
import threading
import time
from pathlib import Path
from typing import Dict, MutableMapping, Optional, Tuple, Union

KEY_ENV = "TTBOT_KEY_FILE"
DEFAULT_KEY_FILE = "~/.config/ttbot/key"
MAGIC = b"TTA1"
MAC_BYTES = 32
TRAILER_BYTES = len(MAGIC) + 8 + MAC_BYTES  # 44
KEY_BYTES = 32

PathLike = Union[str, os.PathLike]


class KeyFileError(ValueError):
    """A key file that exists but may not be used: readable by others, or not a key."""


def key_path(path: Optional[PathLike] = None) -> Path:
    """The key file used: `path` if given, else ``$TTBOT_KEY_FILE``, else ``~/.config/ttbot/key``."""
    if path is None:
        path = os.environ.get(KEY_ENV) or DEFAULT_KEY_FILE
    return Path(path).expanduser()


def init_key(path: Optional[PathLike] = None, force: bool = False) -> Path:
    """Makes a new key file (32 random bytes as hex) created with mode 0600, its folder with 0700
    when it has to be made. Refuses to overwrite an existing file unless `force`.

    The key is written whole into a hidden temporary (created 0600, fsynced) and then put in place
    at once: linked to the name, which fails if a file got there meanwhile, or with `force`
    renamed over it. A kill at any moment leaves the old key or the new one, never an empty file."""
    from ttbot import atomic_io

    p = key_path(path)
    if p.exists() and not force:
        raise FileExistsError(f"{p} exists; ttbot key init --force replaces it (every sender needs the new key)")
    p.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    atomic_io.clean_stale(p)
    tmp = atomic_io.temp_name(p, os.getpid())
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(secrets.token_hex(KEY_BYTES) + "\n")
            f.flush()
            os.fsync(f.fileno())
        if force:
            os.replace(tmp, p)
        else:
            try:
                os.link(tmp, p)
            except FileExistsError:
                raise FileExistsError(f"{p} exists; ttbot key init --force replaces it "
                                      "(every sender needs the new key)") from None
    finally:
        tmp.unlink(missing_ok=True)
    atomic_io.fsync_dir(p.parent)
    return p


def read_key(path: PathLike) -> bytes:
    """The key in `path` (64 hex digits, or 32 raw bytes). Raises FileNotFoundError, or
    KeyFileError when group or others may read it (ttbot-rt refuses such a file too)."""
    p = Path(path)
    mode = p.stat().st_mode
    if not stat.S_ISREG(mode):
        raise KeyFileError(f"{p}: not a regular file")
    if mode & 0o077:
        raise KeyFileError(f"{p}: readable by group or others (mode {stat.S_IMODE(mode):04o}); chmod 600 {p}, "
                           "or make a new one with ttbot key init --force")
    data = p.read_bytes()
    if len(data) == KEY_BYTES:
        return data
    text = b"".join(data.split())
    try:
        key = bytes.fromhex(text.decode("ascii"))
    except (UnicodeDecodeError, ValueError):
        key = b""
    if len(key) != KEY_BYTES:
        raise KeyFileError(f"{p}: not a key ({len(data)} bytes; expected 32 bytes or 64 hex digits)")
    return key


_lock = threading.Lock()
_last_counter = 0
_keys: Dict[Tuple[str, int], bytes] = {}
_warned = set()


def load_key(path: Optional[PathLike] = None) -> Optional[bytes]:
    """The key of :func:`key_path` (read once per file version), or None when there is no file."""
    p = key_path(path)
    try:
        mtime = p.stat().st_mtime_ns
    except FileNotFoundError:
        return None
    k = (str(p), mtime)
    if k not in _keys:
        _keys[k] = read_key(p)
    return _keys[k]


def next_counter() -> int:
    """The wall clock in ns, strictly above every counter this process gave before."""
    global _last_counter
    with _lock:
        _last_counter = max(time.time_ns(), _last_counter + 1)
        return _last_counter


def mac(key: bytes, channel: str, counter: int, encoding: bytes) -> bytes:
    """HMAC-SHA256(key, channel | 0x00 | counter (u64 LE) | encoding)."""
    return hmac.new(key, channel.encode() + b"\0" + struct.pack("<Q", counter) + encoding, hashlib.sha256).digest()


def sign(channel: str, encoding: bytes, key: bytes, counter: Optional[int] = None) -> bytes:
    """`encoding` with its trailer; `counter` defaults to :func:`next_counter`."""
    c = next_counter() if counter is None else int(counter)
    return bytes(encoding) + MAGIC + struct.pack("<Q", c) + mac(key, channel, c, bytes(encoding))


def signed(channel: str, encoding: bytes, key_file: Optional[PathLike] = None) -> bytes:
    """`encoding` signed with the key of `key_file` (:func:`key_path`), or unchanged, said once
    on stderr, when there is no key file."""
    key = load_key(key_file)
    if key is not None:
        return sign(channel, encoding, key)
    p = key_path(key_file)
    if str(p) not in _warned:
        _warned.add(str(p))
        print(f"ttbot: no key file {p} (ttbot key init makes one): sending unsigned; ttbot-rt refuses unsigned "
              "models, SHUTDOWN and RESET unless its security section turns signing off", file=sys.stderr)
    return bytes(encoding)


def publish(lc, channel: str, encoding: bytes, key_file: Optional[PathLike] = None) -> bytes:
    """Publishes `encoding` on `channel`, signed (:func:`signed`); returns the bytes sent."""
    data = signed(channel, encoding, key_file)
    lc.publish(channel, data)
    return data


def launcher_env(env: MutableMapping[str, str]) -> MutableMapping[str, str]:
    """For a job that starts ttbot-rt and sends it models or commands: makes sure a key exists
    (:func:`key_path`; made with :func:`init_key` if missing, said in one line) and names it in
    `env`'s ``TTBOT_KEY_FILE``, so that the ttbot-rt and the senders it starts use that key."""
    p = key_path(env.get(KEY_ENV) or None)
    if not p.exists():
        try:
            init_key(p)
            print(f"ttbot: made a key for signing commands and models: {p} (mode 0600)", file=sys.stderr)
        except FileExistsError:
            pass  # a parallel job (another run of the same sweep) made it first: use that one
    env[KEY_ENV] = str(p)
    return env


def _cmd_key_init(args) -> int:
    try:
        p = init_key(args.path, force=args.force)
    except FileExistsError as e:
        print(f"ttbot key init: {e}", file=sys.stderr)
        return 1
    print(f"made {p} (mode 0600): ttbot-rt (security.key_file) and every sender need this same key")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("key", help="the key that signs commands and model pushes (ttbot key init)")
    ks = p.add_subparsers(dest="key_command", required=True)
    i = ks.add_parser("init", help=f"make a new key file, mode 0600 (default ${KEY_ENV} or {DEFAULT_KEY_FILE})")
    i.add_argument("--path", help=f"the key file (default ${KEY_ENV}, else {DEFAULT_KEY_FILE})")
    i.add_argument("--force", action="store_true", help="replace an existing key")
    i.set_defaults(func=_cmd_key_init)
