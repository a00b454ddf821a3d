"""The C++ learned reaction policy (decision/lspi_policy.h) through ttbot._core, against the Python
Q function it reproduces (ttbot.anticipation.policy_model / rbf_basis), and the policy model kind
of ttbot.models against the C++ wire code:

- a policy learned by LSPI in Python and carried by a policy_model_t gives in C++ the Q values
  Python gives, to 1e-12, and the same greedy actions, on random decision states;
- the canonical payload bytes ttbot.models computes have the CRC-32 the C++ code computes;
- a model file round-trips; bad ones raise ValueError with ttbot-rt's reason, and Python's own
  checks (policy_model.check_message) refuse the same ones;
- ttbot-rt started with strike.policy learned and that file decides with it (every TT_DECISION
  carries the file's version, and each racket-frame step's action is Python's greedy action at
  the state it carries); a bad file or a missing one is a configuration error (exit 2) naming it.
"""

import json
import subprocess

import numpy as np
import pytest

from ttbot import _core, models, msgs
from ttbot.anticipation import episodes as eps
from ttbot.anticipation import lspi, policy_model
from ttbot.anticipation.lspi_bench import synthetic_episodes
from ttbot.anticipation.model_file import ModelFileError
from ttbot.anticipation.rbf_basis import RbfBasis, centre_spacing
from test_system import raw_events

RALLIES = {"world": {"opponent": {"enabled": True}},
           "perception": {"ball_source": "projected", "racket": {"source": "truth_plus_noise"}}}
STATE_INDEX = (0, 3, 5)  # time since the swing, predicted X and its variance (the toy episodes' state)


@pytest.fixture(scope="module")
def learned():
    """A policy learned by LSPI on the toy episodes, over decision-state entries 0, 3, 5."""
    samples = eps.from_episodes(synthetic_episodes(120, T=30, R=3, seed=2))
    b = RbfBasis.fit(samples.table, 40, 1.0)
    basis = RbfBasis(b.offset, b.scale, b.centres, centre_spacing(b.centres))
    res = lspi.lspi(basis, samples, ridge=1e-6)
    assert res.converged
    return policy_model.PolicyModel(STATE_INDEX, basis, res.weights, 0.0, len(samples))


@pytest.fixture(scope="module")
def timed():
    """A hand-made policy over the time since the swing (decision-state entry 0): it waits while
    that is below ~0.25 s, then moves to the forehand, the middle after ~0.45 s: a run of waits
    before every move, so that the loop's decision windows have many steps."""
    t = np.linspace(0.0, 0.7, 15)
    basis = RbfBasis(np.zeros(1), np.ones(1), t[:, None], 0.05)
    K = len(t)
    w = np.zeros(4 * K + 2)
    w[:K] = np.where(t < 0.25, 1.0, 0.0)  # wait
    w[K:2 * K] = 0.5  # forehand
    w[2 * K:3 * K] = np.where(t > 0.45, 0.8, 0.0)  # middle
    w[-2:] = [-1.0, 1.0]
    return policy_model.PolicyModel((0,), basis, w)


def decision_states(model, rng, n):
    """Random decision states (n, 27) whose model entries lie around the training states."""
    X = rng.normal(size=(n, policy_model.STATE_SIZE))
    centres = model.basis.centres[rng.integers(model.basis.K, size=n)]
    X[:, model.state_index] = model.basis.offset + model.basis.scale * (centres + 0.7 * rng.normal(size=centres.shape))
    return X


def test_cpp_q_equals_python_q(learned, tmp_path):
    path = learned.save(tmp_path / "policy.model", version=12)
    cpp = _core.LspiPolicy.from_file(str(path))
    assert (cpp.version, cpp.n_state, cpp.n_centres, cpp.epsilon) == (12, 3, 40, 0.0)
    X = decision_states(learned, np.random.default_rng(3), 2000)
    q_py, q_cpp = learned.q(X), cpp.q(X)
    np.testing.assert_allclose(q_cpp, q_py, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(cpp.greedy(X), learned.greedy(X))
    assert np.ptp(q_py) > 0.5 and len(np.unique(learned.greedy(X))) == 4  # a real policy, every action
    # The file's model is the saved one.
    back = policy_model.PolicyModel.load(path)
    np.testing.assert_array_equal(back.q(X), q_py)
    assert back.n_samples == learned.n_samples and list(back.state_index) == list(STATE_INDEX)


def test_python_payload_checksum_equals_the_cpp_one(learned):
    rng = np.random.default_rng(1)
    for trial in range(5):
        m = learned.message(version=trial + 1)
        m.weights = (np.asarray(m.weights) * rng.uniform(0.5, 2.0)).tolist()
        m.epsilon = float(rng.uniform())
        m.n_samples = int(rng.integers(0, 10**6))
        if trial == 4:
            m.centres[2][1] = float("nan")  # bits as they are, NaN included
        py = models.checksum(models.policy_payload(m))
        assert py == _core.policy_model_checksum(m.encode())
        m.weights[0] += 1e-9
        assert models.checksum(models.policy_payload(m)) != py
    m = models.message("policy", {"message": learned.message()}, version=3)
    assert _core.LspiPolicy.from_bytes(m.encode()).version == 3  # Python's checksum passes C++'s check


def _resealed(m):
    m.checksum = models.checksum(models.policy_payload(m))
    return m


@pytest.mark.parametrize("defect, reason", [
    (lambda m: m.weights.__setitem__(7, float("nan")), r"weights\[7\] is nan"),
    (lambda m: m.state_index.__setitem__(1, 27), r"state_index\[1\] is 27, not an entry of the decision state"),
    (lambda m: m.state_index.__setitem__(2, m.state_index[0]), r"state_index\[2\] repeats entry 0"),
    (lambda m: setattr(m, "sigma_s", 0.0), "sigma_s is 0, must be > 0"),
    (lambda m: setattr(m, "epsilon", 2.0), r"epsilon is 2, must be in \[0, 1\]"),
    (lambda m: (setattr(m, "n_weights", m.n_weights - 1), m.weights.pop()),
     r"n_weights 161: a basis of n_centres 40 has 4 n_centres \+ 2 = 162"),
])
def test_bad_models_are_refused_with_the_reason(learned, tmp_path, defect, reason):
    m = learned.message(version=5)
    m.weights, m.state_index = list(m.weights), list(m.state_index)
    defect(m)
    _resealed(m)
    with pytest.raises(ValueError, match=f"^{reason}"):
        _core.LspiPolicy.from_bytes(m.encode())
    path = tmp_path / "bad.model"
    path.write_bytes(m.encode())
    with pytest.raises(ValueError, match=rf"bad\.model: {reason}"):
        _core.LspiPolicy.from_file(str(path))
    with pytest.raises(ModelFileError):
        policy_model.PolicyModel.load(path)  # Python refuses it too


def test_a_stale_checksum_and_a_truncated_message_are_refused(learned):
    m = learned.message(version=5)
    m.epsilon = 0.5  # after the checksum was computed
    with pytest.raises(ValueError, match=r"^checksum \d+ != payload's \d+$"):
        _core.LspiPolicy.from_bytes(m.encode())
    with pytest.raises(ModelFileError, match="checksum"):
        policy_model.PolicyModel.from_message(m)
    with pytest.raises(ValueError, match="^truncated"):
        _core.LspiPolicy.from_bytes(learned.message().encode()[:-3])
    with pytest.raises(ValueError, match="^not a policy_model_t"):
        _core.LspiPolicy.from_bytes(msgs.model_status_t().encode() + bytes(64))


def _run(rt, cfg, tmp_path, name, duration=6):
    log = tmp_path / f"{name}.lcmlog"
    path = tmp_path / f"{name}.yaml"
    path.write_text(json.dumps(cfg))
    res = subprocess.run([str(rt), "--config", str(path), "--clock", "fast", "--duration", str(duration),
                          "--lcm-url", "memq://", "--log", str(log)], capture_output=True, text=True, timeout=180)
    return res, log


def test_ttbot_rt_decides_with_a_learned_policy_file(rt, timed, tmp_path):
    path = timed.save(tmp_path / "start.policy", version=77)
    cfg = {**RALLIES, "strike": {"policy": "learned", "policy_model": str(path)}}
    res, log = _run(rt, cfg, tmp_path, "learned")
    assert res.returncode == 0, res.stderr
    decisions = [msgs.decision_t.decode(d) for _, _, c, d in raw_events(log) if c == "TT_DECISION"]
    racket = [d for d in decisions if d.step_source == msgs.decision_t.SOURCE_RACKET_FRAME]
    assert len(racket) > 10, len(racket)
    assert all(d.policy_version == 77 and not d.explore for d in decisions)
    assert all(d.action == 0 for d in decisions if d.step_source == msgs.decision_t.SOURCE_BALL_STATE)
    X = np.array([d.state for d in racket])
    actions = [d.action for d in racket]
    np.testing.assert_array_equal(actions, timed.greedy(X))
    assert {0, 1} <= set(actions), np.bincount(actions, minlength=4)  # it waited, and it moved
    print(f"\n  {len(racket)} racket-frame steps, actions {np.bincount(actions, minlength=4)}")

    bad = timed.message(version=78)
    bad.weights = list(bad.weights)
    bad.weights[3] = float("nan")
    path.write_bytes(_resealed(bad).encode())
    res, _ = _run(rt, cfg, tmp_path, "bad", duration=1)
    assert res.returncode == 2, res.stderr
    assert f"strike.policy_model: {path}: weights[3] is nan" in res.stderr
    res, _ = _run(rt, {**RALLIES, "strike": {"policy": "learned"}}, tmp_path, "none", duration=1)
    assert res.returncode == 2 and "strike.policy_model: strike.policy learned needs a policy_model_t file" in res.stderr
