"""Config overrides: nested dicts, merged in Python and dumped once as YAML text.

The C++ side (``_core.run_system(config, text, log)``, ``_core.load_config(config, text)``)
parses the text as YAML and merges it over the config key by key, so a caller only names the
keys it changes:

    text = dump(merge(fast_vision(), {"executive": {"seed": 3}, "strike": {"enabled": False}}))

Python types map onto YAML types one to one (a float stays a float: ``0.0`` not ``0``; True is
``true``), so what a caller writes is what the loader reads.
"""

from __future__ import annotations

import copy
from typing import Mapping

import yaml


def merge(base: Mapping, extra: Mapping) -> dict:
    """`base` with `extra` merged in, recursively (a key of `extra` wins unless both values are
    mappings, which merge in turn). Neither argument is modified."""
    out = copy.deepcopy(dict(base))
    for key, value in extra.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def dump(overrides: Mapping) -> str:
    """The YAML text of `overrides`, block style, keys in the order given. Raises
    yaml.representer.RepresenterError for a value that is not a plain Python type (a NumPy
    scalar, say), rather than writing a tag the config loader would not read."""
    if not overrides:
        return ""  # nothing to merge: the config as it is
    return yaml.safe_dump(dict(overrides), default_flow_style=False, sort_keys=False)


def in_process_wire() -> dict:
    """The wire of a sweep's run: ``memq://``. A sweep writes its log itself, so nothing needs to
    leave the process, and nothing may reach the machine's interfaces (the network rule)."""
    return {"lcm": {"url": "memq://"}}


def fast_vision(ball_source: str = "projected", racket_source: str = "projected") -> dict:
    """Perception through the fast vision modes (the pipelines on projected detections instead of
    rendered images, ~15x faster): what sweeps run."""
    return {"perception": {"ball_source": ball_source, "racket": {"source": racket_source}}}
