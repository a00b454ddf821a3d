"""A random policy and the learned LSPI reaction policy through ``ttbot/Anticipation-v0``, the
anticipation paper's MDP as a Gymnasium env (python/ttbot/gym/anticipation_env.py).

    python examples/anticipation_gym.py --data DATA --outcomes DIR --gp MODEL --policy POLICY \\
        [--split test] [--episodes 2000] [--seed 0] [--mode table|simulate]

Each policy plays N episodes that the env draws itself (a ball of the split and one of its
recorded repetitions, from the env's seeded RNG); the success rate is printed with its 95 %
Wilson interval. In table mode the learned policy is also walked through the env over every ball
x repetition and compared with the project's offline evaluation of the same episodes
(policy_eval.greedy_success): the value the env's draws estimate.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gymnasium
import numpy as np

import ttbot.gym as tg
from ttbot.anticipation import policy_eval
from ttbot.anticipation.cross_validation import wilson95
from ttbot.anticipation.policy_model import PolicyModel


def play(env, act, n: int, seed: int) -> int:
    """Successes of the policy `act(observation) -> action` in n episodes."""
    wins = 0
    env.reset(seed=seed)
    for _ in range(n):
        obs, _ = env.reset()
        done = False
        while not done:
            obs, reward, done, truncated, _ = env.step(act(obs))
            done = done or truncated
        wins += reward > 0
    return wins


def every_ball(env, act, shape) -> np.ndarray:
    """Success (E, R) of the policy on every ball and repetition, fixed through reset's options."""
    out = np.zeros(shape)
    for e in range(shape[0]):
        for r in range(shape[1]):
            obs, _ = env.reset(options={"episode": e, "repetition": r})
            done = False
            while not done:
                obs, reward, done, truncated, _ = env.step(act(obs))
                done = done or truncated
            out[e, r] = reward > 0
    return out


def line(name: str, k: int, n: int) -> str:
    lo, hi = wilson95(k, n)
    return f"{name:<24}{k:>6} / {n:<6}{100 * k / n:6.1f} %   [{100 * lo:.1f}, {100 * hi:.1f}]"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", type=Path, required=True, help="a `ttbot dataset build` directory")
    p.add_argument("--outcomes", type=Path, help="`ttbot anticipation outcomes` output (DATA/outcomes)")
    p.add_argument("--gp", type=Path, help="the target predictor (DATA/gp.model)")
    p.add_argument("--policy", type=Path, required=True, help="`ttbot anticipation learn` output")
    p.add_argument("--split", default="test", choices=["train", "test", "other"])
    p.add_argument("--episodes", type=int, default=2000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--mode", default="table", choices=["table", "simulate"])
    a = p.parse_args(argv)

    policy = PolicyModel.load(a.policy)
    t0 = time.monotonic()
    env = gymnasium.make(tg.ANTICIPATION_ID, data=a.data, outcomes=a.outcomes, gp=a.gp, split=a.split,
                         mode=a.mode, state_index=policy.state_index)
    u = env.unwrapped
    print(f"{tg.ANTICIPATION_ID}: split {a.split}, {u.n_episodes} balls"
          + (f" x {u.repetitions} repetitions" if u.repetitions else ", moves simulated live")
          + f", observation {env.observation_space}, actions {', '.join(tg.ACTION_NAMES)} "
          f"(loaded in {time.monotonic() - t0:.1f} s)")
    env.action_space.seed(a.seed)
    print(f"{'policy':<24}{'returned':>15}{'success':>9}   95 % Wilson interval")
    t0 = time.monotonic()
    print(line("random", play(env, lambda obs: env.action_space.sample(), a.episodes, a.seed), a.episodes))
    print(line("learned (LSPI, greedy)", play(env, lambda obs: tg.greedy_action(policy, obs), a.episodes, a.seed),
               a.episodes))
    wall = time.monotonic() - t0
    if a.mode == "table":
        offline = policy_eval.greedy_success(policy.basis, policy.weights, u.episodes())
        walked = every_ball(env, lambda obs: tg.greedy_action(policy, obs), offline.shape)
        print(f"learned, every one of the {offline.size} ball x repetition: through the env "
              f"{100 * walked.mean():.2f} %, offline (policy_eval.greedy_success) {100 * offline.mean():.2f} %, "
              f"{int((walked != offline).sum())} differ")
    print(f"{2 * a.episodes} episodes in {wall:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
