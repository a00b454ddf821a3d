"""``ttbot/Anticipation-v0``: the anticipation paper's MDP (Wang et al. 2011, Sec. II-A;
ALGORITHMS.md part A, "MDP") as a Gymnasium environment.

An episode is one incoming ball of a data set's split, walked through its decision steps (the
outcome files' racket frames, outcomes.decision_frames):

- observation: the reaction policy's state at the step, the entries ``state_index`` of the
  27-entry decision state (default mdp_states.STATE_INDEX: time since the swing, target mean X,
  mean Z, variance X, variance Z), built by the same join of data set, GP and outcome tables as
  ``ttbot anticipation learn`` and ``table`` (reaction_commands.load_set_episodes), float32;
- actions: Discrete(4), decision_t.ACTION_*: 0 wait, 1 forehand, 2 middle, 3 backhand;
- wait goes to the next step with reward 0; a wait at the window's last step ends the episode
  with -1 (the window ended without a move: failure, as episodes.py's samples);
- a move cannot be undone: the episode ends with +1 if the ball was returned, -1 if not.

Where a move's outcome comes from (``mode``):

- ``"table"`` (default): the recorded outcome tables (``ttbot anticipation outcomes``); one
  repetition of the ball is drawn at reset with the env's ``np_random``, and a move to pose p at
  step t pays outcomes[t, p, r], so a policy's expected return here is (2 x its success - 1) of
  policy_eval.first_move_success on the same episodes;
- ``"simulate"``: the move is simulated on the spot (outcomes.simulate_move, the code path of
  ``ttbot anticipation outcomes`` for one combination), with an executive seed drawn at reset
  from ``np_random``: a fresh repetition (perception noise) per episode.

``reset(options=...)`` can fix the ball (``episode``), the repetition (``repetition``, table
mode) or the simulator's seed (``sim_seed``, simulate mode), so that a policy can be walked over
every (ball, repetition) exactly.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import List, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium import spaces

from ttbot.anticipation import mdp_states
from ttbot.anticipation import outcomes as oc
from ttbot.anticipation.episodes import N_ACTIONS, WAIT, Episode, check_episodes
from ttbot.anticipation.policy_model import STATE_NAMES, PolicyModel
from ttbot.anticipation.rbf_basis import greedy

ACTION_NAMES = ("wait",) + oc.POSES  # decision_t.ACTION_WAIT, _FOREHAND, _MIDDLE, _BACKHAND
MODES = ("table", "simulate")
SPLITS = {"train": "train", "test": "test", "other": "other_players", "other_players": "other_players"}
PathLike = Union[str, Path]

_FLAGS = {"swing_seen", "target_valid", "racket_seen", "ball_seen"}
_NON_NEGATIVE = {"time_since_swing", "time_since_incoming", "target_var_x", "target_var_z", "racket_confidence"}
_UNIT = {"racket_nx", "racket_ny", "racket_nz"}


def state_bounds(state_index: Sequence[int]):
    """(low, high) of the decision state's entries, from what they are (policy_model.STATE_NAMES):
    flags in [0, 1], times, variances and the racket's confidence >= 0, the racket face's unit
    normal in [-1, 1], positions, velocities and means unbounded."""
    low, high = [], []
    for i in state_index:
        name = STATE_NAMES[i]
        lo, hi = (0.0, 1.0) if name in _FLAGS else (0.0, np.inf) if name in _NON_NEGATIVE else \
            (-1.0, 1.0) if name in _UNIT else (-np.inf, np.inf)
        low.append(lo)
        high.append(hi)
    return np.asarray(low, np.float32), np.asarray(high, np.float32)


def greedy_action(policy: PolicyModel, observation) -> int:
    """The learned policy's greedy action on one observation: argmax_a Q^(s, a) (rbf_basis.greedy,
    ties to wait), as policy_eval.greedy_actions computes it for a whole episode."""
    s = np.asarray(observation, float)[None, :]
    return int(greedy(policy.basis.q(policy.basis.psi(s), policy.weights))[0])


def _need(path: Path, what: str) -> Path:
    if not path.exists():
        raise ValueError(f"{what} {path} does not exist")
    return path


def _same_data(data: Path, outcomes: Path, set_name: str) -> None:
    """The outcome tables must be of this data set (outcomes.json keys them by its files)."""
    from ttbot.dataset import manifest as mf

    meta = outcomes / "outcomes.json"
    if not meta.is_file():
        return  # the per-frame join below still refuses another data set's tables
    m = mf.read(data)
    entry = m["sets"].get(set_name)
    if entry is None:
        return  # load_sets names the missing set
    recorded = json.loads(meta.read_text()).get("data_files", {}).get(entry["file"])
    if recorded is not None and recorded != m["files"].get(entry["file"]):
        raise ValueError(f"{outcomes}: outcome tables of another data set (its {entry['file']} has sha256 "
                         f"{recorded[:12]}..., {data} has {m['files'].get(entry['file'], '?')[:12]}...)")


class AnticipationEnv(gymnasium.Env):
    """The anticipation MDP (module doc). Either ``data`` (a ``ttbot dataset build`` directory,
    with ``outcomes`` and ``gp`` defaulting to DATA/outcomes and DATA/gp.model as the CLI's) or,
    table mode only, ``episodes`` in memory (mdp_states.SetEpisodes, or a list of Episode whose
    states are the entries ``state_index``)."""

    metadata = {"render_modes": []}

    def __init__(self, data: Optional[PathLike] = None, outcomes: Optional[PathLike] = None,
                 gp: Optional[PathLike] = None, split: str = "test", mode: str = "table", *,
                 episodes=None, state_index: Sequence[int] = mdp_states.STATE_INDEX,
                 step: int = oc.Settings.step, ball_source: str = oc.Settings.ball_source,
                 render_mode: Optional[str] = None):
        if mode not in MODES:
            raise ValueError(f"mode {mode!r}: one of {', '.join(MODES)}")
        if split not in SPLITS:
            raise ValueError(f"split {split!r}: one of {', '.join(SPLITS)}")
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r}: this env does not render")
        self.mode, self.split, self.render_mode = mode, SPLITS[split], None
        self.state_index = mdp_states.check_state_index(state_index)
        self._jobs: Optional[List[dict]] = None
        self._outcomes: Optional[List[np.ndarray]] = None
        if episodes is not None:
            if data is not None or mode != "table":
                raise ValueError("episodes in memory are for table mode, without data")
            self._from_episodes(episodes)
        elif data is None:
            raise ValueError("give data (a data set directory) or episodes")
        else:
            data = _need(Path(data), "data set")
            _need(data / "manifest.json", "data set manifest")
            gp = _need(Path(gp) if gp is not None else data / "gp.model", "GP model")
            if mode == "table":
                outcomes = _need(Path(outcomes) if outcomes is not None else data / "outcomes", "outcomes directory")
                self._load_tables(data, outcomes, gp)
            else:
                self._load_simulation(data, gp, step, ball_source)
        low, high = state_bounds(self.state_index)
        for e, s in enumerate(self._states):
            if s.shape[1] != len(low):
                raise ValueError(f"episode {e}: states have {s.shape[1]} entries, state_index has {len(low)}")
            bad = np.flatnonzero(((s < low) | (s > high)).any(1))
            if len(bad):
                raise ValueError(f"episode {e}, step {bad[0]}: state {s[bad[0]].tolist()} is outside the bounds "
                                 f"of {[STATE_NAMES[i] for i in self.state_index]}")
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Discrete(N_ACTIONS)
        self._e: Optional[int] = None

    # --- the episodes -----------------------------------------------------------------------

    def _from_episodes(self, episodes) -> None:
        if isinstance(episodes, mdp_states.SetEpisodes):
            taus = episodes.tau_s
            episodes = [Episode(d[:, self.state_index], ep.outcomes)
                        for ep, d in zip(episodes.episodes, episodes.decision_states)]
        else:
            taus = None
        check_episodes(episodes)
        self._states = [np.asarray(ep.states, float) for ep in episodes]
        self._outcomes = [np.asarray(ep.outcomes, np.int8) for ep in episodes]
        self._taus = taus  # None: episodes without reaction times

    def _load_tables(self, data: Path, outcomes: Path, gp: Path) -> None:
        from ttbot.anticipation import reaction_commands

        _same_data(data, outcomes, self.split)
        try:
            se = reaction_commands.load_set_episodes(data, outcomes, gp, [self.split])[self.split]
        except (FileNotFoundError, KeyError) as e:
            raise ValueError(e.args[0] if e.args else str(e)) from e
        self._from_episodes(se)

    def _load_simulation(self, data: Path, gp: Path, step: int, ball_source: str) -> None:
        from ttbot import paths
        from ttbot.anticipation import cross_validation as cv
        from ttbot.anticipation import samples as smp
        from ttbot.anticipation.target_model import TargetModel

        settings = oc.Settings(reps=1, step=step, ball_source=ball_source)
        settings.check()
        model = TargetModel.load(gp)
        try:
            table = cv.load_sets(data, [self.split])[self.split]
        except (FileNotFoundError, KeyError) as e:
            raise ValueError(e.args[0] if e.args else str(e)) from e
        # stroke_jobs leaves out strokes whose outcome file exists: under /dev/null none does.
        jobs = oc.stroke_jobs(table, self.split, settings, str(paths.find_default_config()), Path(os.devnull))
        since = smp.swing_since(table)
        self._states, self._taus, self._jobs = [], [], []
        for i, job in enumerate(jobs):
            rows = oc.decision_frames(table, i, since, step)
            if len(rows) == 0:
                continue  # perception never saw this stroke's swing: no decision step, no episode
            d = mdp_states.decision_states(table, model, rows, since)
            self._states.append(d[:, self.state_index])
            self._taus.append(np.asarray(job["tau_us"], float) * 1e-6)
            self._jobs.append(job)
        if not self._jobs:
            raise ValueError(f"{data}: set {self.split!r} has no stroke with a decision step")

    @property
    def n_episodes(self) -> int:
        return len(self._states)

    @property
    def repetitions(self) -> Optional[int]:
        """R of the outcome tables (table mode), None when simulating."""
        return None if self._outcomes is None else self._outcomes[0].shape[2]

    def episodes(self) -> List[Episode]:
        """The env's episodes (table mode), in their reset(options={"episode": e}) order: what
        policy_eval scores a policy on offline."""
        if self._outcomes is None:
            raise ValueError("simulate mode has no outcome tables")
        return [Episode(s, o) for s, o in zip(self._states, self._outcomes)]

    # --- the MDP ----------------------------------------------------------------------------

    def _obs(self) -> np.ndarray:
        return self._states[self._e][self._t].astype(np.float32)

    def _info(self) -> dict:
        info = {"episode": self._e, "step": self._t, "steps": len(self._states[self._e])}
        if self._taus is not None:  # the move's start relative to the opponent's contact
            info["tau_s"] = float(self._taus[self._e][self._t])
        info["repetition" if self._jobs is None else "sim_seed"] = self._rep
        return info

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"episode", "repetition", "sim_seed"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}: episode, repetition (table mode), "
                             "sim_seed (simulate mode)")
        e = options.get("episode")
        e = int(self.np_random.integers(self.n_episodes)) if e is None else int(e)
        if not 0 <= e < self.n_episodes:
            raise ValueError(f"episode {e}: 0..{self.n_episodes - 1}")
        if self._jobs is None:
            if "sim_seed" in options:
                raise ValueError("sim_seed is for simulate mode")
            r = options.get("repetition")
            r = int(self.np_random.integers(self.repetitions)) if r is None else int(r)
            if not 0 <= r < self.repetitions:
                raise ValueError(f"repetition {r}: 0..{self.repetitions - 1}")
        else:
            if "repetition" in options:
                raise ValueError("repetition is for table mode; simulate mode takes sim_seed")
            r = options.get("sim_seed")
            # outcomes.rep_seed's range: 6 bytes
            r = int(self.np_random.integers(1 << 48)) if r is None else int(r)
        self._e, self._t, self._rep, self._done = e, 0, r, False
        return self._obs(), self._info()

    def step(self, action):
        if self._e is None or self._done:
            raise RuntimeError("step() after the episode ended (or before reset()): call reset()")
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r}: one of 0..{N_ACTIONS - 1} ({', '.join(ACTION_NAMES)})")
        a = int(action)
        T = len(self._states[self._e])
        if a == WAIT and self._t < T - 1:
            self._t += 1
            return self._obs(), 0.0, False, False, self._info()
        info = self._info()
        info["action"] = ACTION_NAMES[a]
        if a == WAIT:
            success = False  # the window ended without a move: s_0
            info["ended"] = "window"
        elif self._jobs is None:
            success = bool(self._outcomes[self._e][self._t, a - 1, self._rep] > 0)
            info["ended"] = "move"
        else:
            result = oc.simulate_move(self._jobs[self._e], self._t, oc.POSES[a - 1], self._rep)
            success = bool(result["returned"])
            info["ended"] = "move"
            info["simulation"] = result
        info["success"] = success
        self._done = True
        return self._obs(), 1.0 if success else -1.0, True, False, info
