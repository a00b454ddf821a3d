"""Gymnasium environments of ttbot's learning problems; importing this package registers them:

- ``ttbot/Anticipation-v0``: the anticipation paper's MDP, which preparation pose and when
  (anticipation_env.py).

    import gymnasium, ttbot.gym
    env = gymnasium.make("ttbot/Anticipation-v0", data="DATA", outcomes="DIR", gp="MODEL", split="test")

(or ``gymnasium.make("ttbot.gym:ttbot/Anticipation-v0", ...)``, which imports the package itself).
"""

from __future__ import annotations

import gymnasium

from ttbot.gym.anticipation_env import ACTION_NAMES, AnticipationEnv, greedy_action

ANTICIPATION_ID = "ttbot/Anticipation-v0"

__all__ = ["ACTION_NAMES", "ANTICIPATION_ID", "AnticipationEnv", "greedy_action"]


def _register() -> None:
    # A second import (e.g. importlib.reload) must not re-register: gymnasium warns on an override.
    if ANTICIPATION_ID not in gymnasium.registry:
        gymnasium.register(id=ANTICIPATION_ID, entry_point="ttbot.gym.anticipation_env:AnticipationEnv")


_register()
