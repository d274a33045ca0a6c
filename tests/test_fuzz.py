"""Property-based tests: random, often invalid, input to every API. A rejected call raises a
``ValueError`` that says what was wrong, leaves the state exactly as it was, and the env keeps
working; an accepted one never produces NaN or inf."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import swarm_env

VALUE = st.one_of(
    st.just("ok"),
    st.just("nan"),
    st.just("inf"),
    st.just("huge"),
    st.just("shape"),
    st.just("str"),
    st.just("bool"),
    st.just("none"),
    st.just("int"),
)


def _action(kind: str, dim: int, rng: np.random.Generator):
    return {
        "ok": rng.normal(size=dim).astype(np.float32),
        "nan": np.full(dim, np.nan),
        "inf": np.full(dim, -np.inf),
        "huge": np.full(dim, 1e300),
        "shape": np.zeros(dim + 1),
        "str": np.array(["x"] * dim),
        "bool": np.ones(dim, dtype=bool),
        "none": None,
        "int": np.ones(dim, dtype=np.int64),
    }[kind]


def _state(env):
    snap = env.world.snapshot()
    return {k: np.copy(snap[k]) for k in ("positions", "alive", "t", "steps")}


def _same(a, b):
    return all(np.array_equal(a[k], b[k]) for k in a)


SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(
    kinds=st.lists(VALUE, min_size=5, max_size=5),
    drop=st.booleans(),
    extra=st.sampled_from([None, "agent_99", "agent_0_x", 3]),
    seed=st.integers(0, 2**16),
)
def test_parallel_env_fuzz(kinds, drop, extra, seed):
    env = swarm_env.parallel_env("paper_2d_swarm", n_agents=5, max_cycles=3, domain_radius=1.0)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(5):
        actions = {a: _action(k, 2, rng) for a, k in zip(env.agents, kinds)}
        if drop and actions:
            actions.pop(next(iter(actions)))
        if extra is not None:
            actions[extra] = np.zeros(2)
        before = _state(env)
        try:
            obs, rew, *_ = env.step(actions)
        except ValueError as err:
            assert str(err)  # says something
            assert _same(before, _state(env))
            if not env.agents:
                env.reset(seed=seed)
            env.step({a: np.zeros(2) for a in env.agents})  # still works
            continue
        assert all(np.isfinite(o).all() for o in obs.values())
        assert all(np.isfinite(r) for r in rew.values())
        if not env.agents:
            with pytest.raises(ValueError, match="episode is over"):
                env.step({})
            env.reset(seed=seed)


@SETTINGS
@given(kinds=st.lists(VALUE, min_size=12, max_size=12), seed=st.integers(0, 2**16))
def test_aec_env_fuzz(kinds, seed):
    env = swarm_env.env("paper_2d_sparsing", max_cycles=3)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for kind in kinds:
        if not env.agents:
            break
        agent = env.agent_selection
        done = env.terminations[agent] or env.truncations[agent]
        action = None if done else _action(kind, 2, rng)
        before = _state(env.unwrapped)
        try:
            env.step(action)
        except ValueError as err:
            assert agent in str(err)
            assert env.agent_selection == agent and _same(before, _state(env.unwrapped))
            env.step(np.zeros(2))


@SETTINGS
@given(kind=VALUE, shape_ok=st.booleans(), seed=st.integers(0, 2**16), options=st.sampled_from([None, {}, {"x": 1}]))
def test_central_env_fuzz(kind, shape_ok, seed, options):
    import warnings

    import gymnasium

    env = gymnasium.make("swarm_env/BoundaryCentral-v0", scenario="paper_2d_sparsing", max_cycles=2).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env.reset(seed=seed, options=options)
    rng = np.random.default_rng(seed)
    a = _action(kind, 8 if shape_ok else 7, rng)
    before = _state(env)
    try:
        obs, rew, term, trunc, _ = env.step(a)
    except ValueError as err:
        assert str(err) and _same(before, _state(env))
        env.step(np.zeros(8))
        return
    assert np.isfinite(obs).all() and np.isfinite(rew)


@pytest.mark.parametrize("seed", [-1, 1.5, "7", True])
def test_reset_rejects_odd_seeds(seed):
    env = swarm_env.parallel_env("paper_2d_single")
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=seed)


@pytest.mark.parametrize("options", [5, {"start_positions": "abc"}, {"start_positions": [[np.nan, 0.0]]}])
def test_reset_rejects_odd_options(options):
    env = swarm_env.parallel_env("paper_2d_single")
    with pytest.raises(ValueError, match="options"):
        env.reset(options=options)
    env.reset(seed=0)


def test_huge_actions_move_at_the_speed_limit():
    env = swarm_env.parallel_env("paper_2d_single", v_max=3.0)
    env.reset(seed=0)
    x0 = env.positions.copy()
    env.step({"agent_0": np.array([1e300, 1e300])})
    np.testing.assert_allclose(np.linalg.norm(env.positions - x0), 0.03)


@SETTINGS
@given(
    kind=st.sampled_from(["ok", "nan", "inf", "huge", "shape", "str", "list"]),
    frame=st.sampled_from(["world", "gradient"]),
    seed=st.integers(0, 2**16),
)
def test_vector_env_fuzz(kind, frame, seed):
    venv = swarm_env.vector_env(
        "paper_2d_swarm", num_envs=2, frame=frame, max_cycles=4, n_agents=5, failure_schedule=((0.02, 1),)
    )
    venv.seed(seed)
    venv.reset()
    rng = np.random.default_rng(seed)
    n = venv.num_envs
    actions = {
        "ok": rng.uniform(-1, 1, (n, 2)).astype(np.float32),
        "nan": np.full((n, 2), np.nan, np.float32),
        "inf": np.full((n, 2), np.inf),
        "huge": np.full((n, 2), 1e30),
        "shape": np.zeros((n, 3)),
        "str": np.full((n, 2), "a"),
        "list": [[0.0, 0.0]] * (n - 1),
    }[kind]
    before = _state(venv)
    try:
        obs, rew, done, infos = venv.step(actions)
    except (ValueError, TypeError) as err:
        assert str(err) and _same(before, _state(venv))
        obs, rew, done, infos = venv.step(np.zeros((n, 2), np.float32))  # keeps working
    assert np.isfinite(obs).all() and np.isfinite(rew).all() and len(infos) == n


def test_policies_far_from_the_bumps_stay_finite():
    """Far from every bump grad C vanishes: the laws' divisions are guarded."""
    from baselines import make_policy

    for scenario, name in (("paper_2d_swarm", "snake"), ("paper_2d_swarm", "snake-faithful"), ("paper_2d_single", "gradient-tangent"),
                           ("paper_3d_curve", "snake"), ("paper_3d_surface", "surface-snake")):
        env = swarm_env.parallel_env(scenario, domain_radius=1e6)
        n, dim = env.config.n_agents, env.config.dim
        far = 40.0 + 0.5 * np.arange(n * dim, dtype=float).reshape(n, dim)
        obs, _ = env.reset(options={"start_positions": far})
        policy = make_policy(name, env)
        for _ in range(3):
            actions = policy(obs)
            assert all(np.isfinite(a).all() for a in actions.values()), (scenario, name)
            obs, rew, *_ = env.step(actions)
            assert all(np.isfinite(o).all() for o in obs.values()) and all(np.isfinite(r) for r in rew.values())


def test_same_trajectory_across_processes_with_faults_on():
    import subprocess
    import sys

    code = (
        "import numpy as np, swarm_env\n"
        "e = swarm_env.parallel_env('paper_2d_swarm_lossy', noise_c=0.01, noise_grad=0.05, failure_rate=0.5, actuation_lag=0.05)\n"
        "e.reset(seed=7)\n"
        "for _ in range(80):\n"
        "    if not e.agents: break\n"
        "    e.step({a: np.full(2, 0.5) for a in e.agents})\n"
        "print(repr(e.world.positions.sum()), e.agents)\n"
    )
    runs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout for _ in range(2)}
    assert len(runs) == 1
