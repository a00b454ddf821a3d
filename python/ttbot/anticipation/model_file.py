"""Model files of the anticipation's learned models (target_model.py, policy_model.py): a file is
the LCM encoding of the model's message, the one ``ttbot model push`` sends, so that ttbot-rt
checks a file and a push alike; written atomically (a temporary file renamed over the path)."""

from __future__ import annotations

from pathlib import Path
from typing import Union


class ModelFileError(ValueError):
    """A model file or message that is not a valid model; the text names what is wrong."""


def write_atomic(path: Union[str, Path], data: bytes) -> Path:
    from ttbot import atomic_io

    return atomic_io.write_bytes(path, data)


def read_message(path: Union[str, Path], msg_type):
    """The message of type `msg_type` (a ttbot.msgs class) a file holds."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ModelFileError(f"{path}: cannot read ({e.strerror})") from None
    try:
        return msg_type.decode(data)
    except Exception as e:  # wrong fingerprint, short file
        raise ModelFileError(f"{path}: not a {msg_type.__name__} file ({e})") from None
