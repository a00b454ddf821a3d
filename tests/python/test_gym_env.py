"""The Gymnasium env of the anticipation MDP (python/ttbot/gym/): rewards on outcome tables whose
answers are known by construction, seeding, the learned policy through the env against the
project's own offline evaluation (policy_eval), and the file-backed and live-simulated modes on a
tiny data set recorded here."""

from __future__ import annotations

import json
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ttbot.gym as tg
from ttbot import overrides as ov
from ttbot import paths
from ttbot.anticipation import fit, mdp_states, policy_cv, policy_eval
from ttbot.anticipation import outcomes as oc
from ttbot.anticipation import samples as smp
from ttbot.anticipation.episodes import Episode
from ttbot.anticipation.policy_model import PolicyModel
from ttbot.dataset import extract, record
from ttbot.dataset import manifest as mf
from ttbot.dataset import table as tbl

# check_env's two warnings about unbounded entries: the GP's means have no bound (state_bounds).
_INFINITE_BOUNDS = ("minimum value is -infinity", "maximum value is infinity")


def _check(env) -> None:
    """check_env passes, and warns of nothing but the unbounded entries."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    other = [str(w.message) for w in caught if not any(s in str(w.message) for s in _INFINITE_BOUNDS)]
    assert not other, other


def _state(T, mean_x=0.0, var_x=0.04):
    """(T, 5) states on mdp_states.STATE_INDEX: time since swing, mean X, mean Z, var X, var Z;
    float32 values, so that the observation is the state exactly."""
    s = np.zeros((T, 5))
    s[:, 0] = np.arange(T) / 30.0
    s[:, 1] = mean_x
    s[:, 2] = 1.0
    s[:, 3] = var_x
    s[:, 4] = 0.01
    return s.astype(np.float32).astype(float)


def _only_forehand_at(T=6, k=3, R=4):
    """Only the forehand at step k returns the ball, in every repetition."""
    out = -np.ones((T, 3, R), np.int8)
    out[k, 0, :] = 1
    return Episode(_state(T), out)


# --- known answers ----------------------------------------------------------------------------

def test_only_the_move_that_succeeds_pays_plus_one_and_waiting_to_the_end_fails():
    T, k = 6, 3
    env = tg.AnticipationEnv(episodes=[_only_forehand_at(T, k)])
    for t in range(T):
        for a in (1, 2, 3):
            env.reset(seed=0)
            for _ in range(t):
                obs, r, term, trunc, info = env.step(0)
                assert (r, term, trunc) == (0.0, False, False)
            obs, r, term, trunc, info = env.step(a)
            assert term and not trunc
            assert r == (1.0 if (t, a) == (k, 1) else -1.0), (t, a)
            assert info["success"] == (r > 0) and info["action"] == tg.ACTION_NAMES[a] and info["step"] == t
    env.reset(seed=0)
    for t in range(T):
        obs, r, term, trunc, info = env.step(0)
        np.testing.assert_array_equal(obs, _state(T)[min(t + 1, T - 1)])
        assert term == (t == T - 1) and r == (-1.0 if t == T - 1 else 0.0)
    assert info["ended"] == "window" and not info["success"]
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)


def test_the_repetition_drawn_at_reset_is_the_one_that_pays():
    """Outcomes differ by repetition: the reward is the drawn repetition's, every repetition is
    drawn, and reset's options pick one."""
    T, R = 4, 5
    out = -np.ones((T, 3, R), np.int8)
    out[:, 1, [0, 3]] = 1  # the middle returns the ball in repetitions 0 and 3 only
    env = tg.AnticipationEnv(episodes=[Episode(_state(T), out)])
    env.reset(seed=11)
    seen = set()
    for _ in range(60):
        _, info = env.reset()
        _, r, *_ = env.step(2)
        assert r == (1.0 if info["repetition"] in (0, 3) else -1.0)
        seen.add(info["repetition"])
    assert seen == set(range(R))
    env.reset(options={"episode": 0, "repetition": 4})
    assert env.step(2)[1] == -1.0
    with pytest.raises(ValueError, match="repetition 5"):
        env.reset(options={"repetition": 5})
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"ball": 0})


def test_check_env_and_registration():
    env = gymnasium.make(tg.ANTICIPATION_ID, episodes=[_only_forehand_at(),
                                                      Episode(_state(3, 0.3), -np.ones((3, 3, 4), np.int8))]).unwrapped
    _check(env)
    assert env.action_space == gymnasium.spaces.Discrete(4)
    assert env.observation_space.dtype == np.float32 and env.observation_space.shape == (5,)
    np.testing.assert_array_equal(env.observation_space.low[[0, 3, 4]], 0.0)  # a time and two variances
    made = gymnasium.make(tg.ANTICIPATION_ID, episodes=[_only_forehand_at()])
    assert isinstance(made.unwrapped, tg.AnticipationEnv)
    assert tg.ANTICIPATION_ID in gymnasium.registry


def test_bad_construction_is_refused_by_name():
    with pytest.raises(ValueError, match="mode 'live'"):
        tg.AnticipationEnv(episodes=[_only_forehand_at()], mode="live")
    with pytest.raises(ValueError, match="split 'dev'"):
        tg.AnticipationEnv(episodes=[_only_forehand_at()], split="dev")
    with pytest.raises(ValueError, match="give data"):
        tg.AnticipationEnv()
    with pytest.raises(ValueError, match="states have 3 entries, state_index has 5"):
        tg.AnticipationEnv(episodes=[Episode(np.zeros((2, 3)), -np.ones((2, 3, 1), np.int8))])
    neg = _state(3)
    neg[1, 3] = -0.1  # a negative variance is no state of this MDP
    with pytest.raises(ValueError, match="step 1.*outside the bounds"):
        tg.AnticipationEnv(episodes=[Episode(neg, -np.ones((3, 3, 1), np.int8))])
    with pytest.raises(ValueError, match="data set /nonexistent"):
        tg.AnticipationEnv(data="/nonexistent")


def test_seeding_reproduces_the_draws():
    eps = [Episode(_state(3, x), np.where(np.random.default_rng(i).random((3, 3, 5)) < 0.5, 1, -1).astype(np.int8))
           for i, x in enumerate(np.linspace(-0.5, 0.5, 20))]

    def draws(seed, n=30):
        env = tg.AnticipationEnv(episodes=eps)
        out = [env.reset(seed=seed)[1]]
        out += [env.reset()[1] for _ in range(n - 1)]
        return [(i["episode"], i["repetition"]) for i in out]

    assert draws(5) == draws(5)
    assert draws(5) != draws(6)
    assert len(set(draws(5))) > 10


# --- the learned policy through the env -------------------------------------------------------

def _world(n=80, T=12, R=5, seed=0):
    """Balls to one of three regions (mean X -0.5, 0, +0.5 once the prediction is sure, 0 before);
    a move to the ball's own pose returns it with probability 0.9 until step 8, any other pose
    with 0.3 early only: a policy that learns to wait for the prediction, but not to 100 %."""
    rng = np.random.default_rng(seed)
    eps = []
    for _ in range(n):
        region = int(rng.integers(3))
        sure = np.arange(T) >= 4
        s = _state(T)
        s[:, 1] = np.where(sure, (-0.5, 0.0, 0.5)[region], 0.0)
        s[:, 3] = np.where(sure, 0.01, 0.2)
        s = s.astype(np.float32).astype(float)
        p = np.zeros((T, 3))
        p[:, region] = np.where(np.arange(T) < 8, 0.9, 0.0)
        p[:4, [q for q in range(3) if q != region]] = 0.3
        eps.append(Episode(s, np.where(rng.random((T, 3, R)) < p[:, :, None], 1, -1).astype(np.int8)))
    return eps


@pytest.fixture(scope="module")
def learned():
    train, test = _world(seed=1), _world(seed=2)
    basis, res = policy_cv.fit(train, 20, 1.0, 1e-6)
    assert res.converged
    return PolicyModel(np.asarray(mdp_states.STATE_INDEX), basis, res.weights), test


def test_the_learned_policy_through_the_env_scores_what_policy_eval_says(learned):
    """Every (ball, repetition) walked through the env with the greedy policy: the success matrix
    is policy_eval.greedy_success's, entry by entry; and episodes the env draws itself score the
    entries it drew."""
    policy, test = learned
    offline = policy_eval.greedy_success(policy.basis, policy.weights, test)  # (E, R)
    assert 0.5 < offline.mean() < 0.99  # neither trivial nor perfect: the comparison can fail
    env = tg.AnticipationEnv(episodes=test)
    through = np.zeros_like(offline)
    for e in range(len(test)):
        for r in range(offline.shape[1]):
            obs, _ = env.reset(options={"episode": e, "repetition": r})
            done = False
            while not done:
                obs, reward, done, _, info = env.step(tg.greedy_action(policy, obs))
            through[e, r] = reward > 0
    np.testing.assert_array_equal(through, offline)
    env.reset(seed=3)
    for _ in range(100):
        obs, info = env.reset()
        done = False
        while not done:
            obs, reward, done, _, last = env.step(tg.greedy_action(policy, obs))
        assert (reward > 0) == offline[info["episode"], info["repetition"]]


# --- a tiny data set: the file-backed and the live-simulated env ------------------------------

SEED = 4242


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """8 s of rallies of player A as a data set (its train split), a small GP fitted on it, and
    its outcome tables (2 repetitions, every 12th racket frame)."""
    from ttbot import _core

    d = tmp_path_factory.mktemp("gym")
    cfg = str(paths.find_default_config())
    o = ov.merge(record.SimRecorder(config=cfg).base_overrides(),
                 {"executive": {"duration_s": 8.0, "seed": SEED}, "world": {"opponent": {"player": "A"}}})
    _core.run_system(cfg, ov.dump(o), str(d / "rec.lcmlog"))
    table = extract.extract_log(d / "rec.lcmlog", SEED)
    assert tbl.n_rows(table, "stroke") >= 3
    data = d / "data"
    data.mkdir()
    tbl.save(table, data / "train.npz")
    m = mf.new(SEED, "test")
    m["sets"]["train"] = {"file": "train.npz"}
    mf.add_file(m, data, "train.npz")
    mf.write(data, m)
    gp = fit.fit(smp.samples(table), fit.FitOptions(budget=10, max_block=16, n_opt=60, restarts=0)).save(d / "gp.model")
    settings = oc.Settings(reps=2, step=12)
    oc.compute_tables({"train": tbl.load(data / "train.npz")}, d / "outcomes", settings, m, workers=1)
    return {"data": data, "gp": gp, "outcomes": d / "outcomes", "settings": settings, "dir": d}


def _file_env(rec, **kw):
    return gymnasium.make(tg.ANTICIPATION_ID, data=rec["data"], outcomes=rec["outcomes"], gp=rec["gp"],
                          split="train", **kw).unwrapped


def test_the_file_env_is_the_join_of_data_set_gp_and_outcome_tables(recorded):
    from ttbot.anticipation.target_model import TargetModel

    env = _file_env(recorded)
    _check(env)
    table = tbl.load(recorded["data"] / "train.npz")
    sos = oc.load_set(recorded["outcomes"], "train", table)
    se = mdp_states.set_episodes(table, sos, TargetModel.load(recorded["gp"]))
    assert env.n_episodes == len(se) and env.repetitions == 2
    for e, (ep, so) in enumerate(zip(se.episodes, sos)):
        for r in range(2):
            for t in range(ep.T):
                for a in (1, 2, 3):
                    obs, info = env.reset(options={"episode": e, "repetition": r})
                    for _ in range(t):
                        obs, *_ = env.step(0)
                    np.testing.assert_array_equal(obs, ep.states[t].astype(np.float32))
                    assert info["tau_s"] == pytest.approx(so.tau_s[0])
                    _, reward, done, _, _ = env.step(a)
                    assert done and reward == (1.0 if so.returned[t, a - 1, r] else -1.0)


def test_the_file_env_names_missing_and_mismatched_inputs(recorded, tmp_path):
    rec = recorded
    with pytest.raises(ValueError, match="GP model .*nope.model does not exist"):
        _file_env({**rec, "gp": rec["dir"] / "nope.model"})
    with pytest.raises(ValueError, match="outcomes directory .*missing does not exist"):
        _file_env({**rec, "outcomes": tmp_path / "missing"})
    with pytest.raises(ValueError, match="missing set test"):
        gymnasium.make(tg.ANTICIPATION_ID, data=rec["data"], outcomes=rec["outcomes"], gp=rec["gp"], split="test")
    # Outcome tables keyed by another data set's file.
    other = tmp_path / "other"
    (other / "train").mkdir(parents=True)
    meta = json.loads((rec["outcomes"] / "outcomes.json").read_text())
    meta["data_files"]["train.npz"] = "0" * 64
    (other / "outcomes.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="outcome tables of another data set"):
        _file_env({**rec, "outcomes": other})
    # Missing stroke files, then a stroke's file that is another stroke's.
    del meta["data_files"]
    (other / "outcomes.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="outcome files of set 'train' are missing"):
        _file_env({**rec, "outcomes": other})
    files = sorted((rec["outcomes"] / "train").glob("*.npz"))
    for f, g in zip(files, files[1:] + files[:1]):
        (other / "train" / f.name).write_bytes(g.read_bytes())
    with pytest.raises(ValueError, match="the outcome table is of stroke"):
        _file_env({**rec, "outcomes": other})


def test_the_simulated_move_is_the_outcome_tables_for_the_same_seed(recorded):
    """simulate mode, with the seed of the outcome files' repetition 0: every (step, pose) of a
    stroke returns the ball exactly when `ttbot anticipation outcomes` says, from the same states
    as the table mode; a seed drawn by the env is reproducible."""
    rec = recorded
    env = _file_env(rec, mode="simulate", step=rec["settings"].step)
    tables = _file_env(rec)
    assert env.n_episodes == tables.n_episodes and env.repetitions is None
    table = tbl.load(rec["data"] / "train.npz")
    so = oc.load_set(rec["outcomes"], "train", table)[0]
    with np.load(rec["outcomes"] / "train" / f"{so.stroke_seed}_{so.stroke_id}.npz") as z:
        seed, min_distance = int(z["seeds"][0]), z["min_distance"]
    # The seed matters: the repetitions' perception noise moves the racket's closest approach.
    assert (min_distance[..., 0] != min_distance[..., 1]).any()
    for t in range(len(so.tau_s)):
        for a in (1, 2, 3):
            obs, info = env.reset(options={"episode": 0, "sim_seed": seed})
            want, _ = tables.reset(options={"episode": 0, "repetition": 0})
            assert info["sim_seed"] == seed
            for _ in range(t):
                obs, *_ = env.step(0)
                want, *_ = tables.step(0)
            np.testing.assert_array_equal(obs, want)
            _, reward, done, _, info = env.step(a)
            assert done and reward == (1.0 if so.returned[t, a - 1, 0] else -1.0), (t, a, info["simulation"])
            assert info["simulation"]["min_distance"] == min_distance[t, a - 1, 0]
    runs = []
    for _ in range(2):
        obs, info = env.reset(seed=9)
        runs.append((info["episode"], info["sim_seed"], env.step(2)[1]))
    assert runs[0] == runs[1]
    with pytest.raises(ValueError, match="repetition is for table mode"):
        env.reset(options={"repetition": 0})
