"""Model files of the anticipation's learned models (target_model.py, policy_model.py): a file is
the LCM encoding of the model's message, the one ``ttbot model push`` sends, so that ttbot-rt
checks a file and a push alike; written atomically (a temporary file renamed over the path)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Union


class ModelFileError(ValueError):
    """A model file or message that is not a valid model; the text names what is wrong."""


def write_atomic(path: Union[str, Path], data: bytes) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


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
