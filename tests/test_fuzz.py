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


#: The kinds of ``_action`` every API must accept (finite real numbers of the right shape;
#: huge ones are clipped to the speed limit); every other kind must be rejected.
VALID = frozenset({"ok", "huge", "int"})


def _state(env):
    snap = env.world.snapshot()
    return {k: np.copy(snap[k]) for k in ("positions", "alive", "t", "steps")}


def _same(a, b):
    return all(np.array_equal(a[k], b[k]) for k in a)


SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("kind", sorted(VALID))
def test_every_api_accepts_the_valid_action_kinds(kind):
    """Each valid kind (float32, int, huge) is accepted by the parallel, AEC, central and vector
    APIs, and the world takes the step (an env that rejects any of them fails here)."""
    import gymnasium

    rng = np.random.default_rng(0)
    par = swarm_env.parallel_env("paper_2d_swarm", n_agents=5)
    par.reset(seed=0)
    obs, rew, *_ = par.step({a: _action(kind, 2, rng) for a in par.agents})
    assert set(obs) == set(rew) == set(par.agents) and par.world.steps[0] == 1
    aec = swarm_env.env("paper_2d_sparsing")
    aec.reset(seed=0)
    for _ in range(4):
        aec.step(_action(kind, 2, rng))
    assert aec.unwrapped.world.steps[0] == 1
    central = gymnasium.make("swarm_env/BoundaryCentral-v3", scenario="paper_2d_sparsing").unwrapped
    central.reset(seed=0)
    obs, rew, *_ = central.step(_action(kind, 8, rng))
    assert central.world.steps[0] == 1 and np.isfinite(obs).all() and np.isfinite(rew)
    venv = swarm_env.vector_env("paper_2d_swarm", num_envs=2, n_agents=5)
    venv.reset()
    obs, rew, *_ = venv.step(np.stack([_action(kind, 2, rng) for _ in range(venv.num_envs)]))
    assert (venv.world.steps == 1).all() and np.isfinite(obs).all() and np.isfinite(rew).all()


@SETTINGS
@given(
    # half the examples draw valid kinds only, so that accepted steps are common
    kinds=st.one_of(st.lists(st.sampled_from(sorted(VALID)), min_size=5, max_size=5), st.lists(VALUE, min_size=5, max_size=5)),
    drop=st.sampled_from([False, False, True]),
    extra=st.sampled_from([None, None, None, "agent_99", "agent_0_x", 3]),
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
        valid = bool(env.agents) and not drop and extra is None and all(k in VALID for k in kinds[: len(env.agents)])
        acting = list(env.agents)
        before = _state(env)
        try:
            obs, rew, *_ = env.step(actions)
        except ValueError as err:
            assert not valid, f"a valid action dict was rejected: {err}"
            assert str(err)  # says something
            assert _same(before, _state(env))
            if not env.agents:
                env.reset(seed=seed)
            env.step({a: np.zeros(2) for a in env.agents})  # still works
            continue
        assert valid, f"an invalid action dict was accepted: kinds {kinds}, drop {drop}, extra {extra!r}"
        assert set(obs) == set(rew) == set(acting)
        assert env.world.steps[0] == before["steps"][0] + 1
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
        last = env.unwrapped.agents and agent == env.unwrapped.agents[-1] and not done
        before = _state(env.unwrapped)
        try:
            env.step(action)
        except ValueError as err:
            assert not done and kind not in VALID, f"a valid action of {agent} was rejected: {err}"
            assert agent in str(err)
            assert env.agent_selection == agent and _same(before, _state(env.unwrapped))
            env.step(np.zeros(2))
            continue
        assert done or kind in VALID, f"an invalid action ({kind}) of {agent} was accepted"
        after = _state(env.unwrapped)
        if last:  # the cycle is complete: the world took one step
            assert after["steps"][0] == before["steps"][0] + 1
            assert all(np.isfinite(env.observe(a)).all() and np.isfinite(env.rewards[a]) for a in env.agents)
        else:  # stored for the end of the cycle, the world untouched, the turn passed on
            assert _same(before, after)
            assert env.agent_selection != agent or not env.agents


@SETTINGS
@given(kind=VALUE, shape_ok=st.booleans(), seed=st.integers(0, 2**16), options=st.sampled_from([None, {}, {"x": 1}]))
def test_central_env_fuzz(kind, shape_ok, seed, options):
    import warnings

    import gymnasium

    env = gymnasium.make("swarm_env/BoundaryCentral-v3", scenario="paper_2d_sparsing", max_cycles=2).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env.reset(seed=seed, options=options)
    rng = np.random.default_rng(seed)
    a = _action(kind, 8 if shape_ok else 7, rng)
    # "shape" adds one entry: on a vector one short it is the right size again
    valid = (kind in VALID and shape_ok) or (kind == "shape" and not shape_ok)
    before = _state(env)
    try:
        obs, rew, term, trunc, _ = env.step(a)
    except ValueError as err:
        assert not valid, f"a valid action was rejected: {err}"
        assert str(err) and _same(before, _state(env))
        env.step(np.zeros(8))
        return
    assert valid, f"an invalid action ({kind}, shape_ok={shape_ok}) was accepted"
    assert env.world.steps[0] == before["steps"][0] + 1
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
    kind=st.sampled_from(["ok", "nan", "inf", "huge", "int", "shape", "str", "list"]),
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
        "int": np.ones((n, 2), np.int64),
        "shape": np.zeros((n, 3)),
        "str": np.full((n, 2), "a"),
        "list": [[0.0, 0.0]] * (n - 1),
    }[kind]
    before = _state(venv)
    try:
        obs, rew, done, infos = venv.step(actions)
    except (ValueError, TypeError) as err:
        assert kind not in ("ok", "huge", "int"), f"a valid action array was rejected: {err}"
        assert str(err) and _same(before, _state(venv))
        obs, rew, done, infos = venv.step(np.zeros((n, 2), np.float32))  # keeps working
    else:
        assert kind in ("ok", "huge", "int"), f"an invalid action array ({kind}) was accepted"
    assert venv.world.steps[0] == before["steps"][0] + 1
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
    """Two fresh interpreters print the same positions, living agents and observations with every
    fault on. Negative controls in the same runs: another seed changes the output; and each fault
    acts, switched off against a run that differs from it in that fault only (the other random
    faults off too, so that no change of the generator's draws stands in for the fault's effect):
    noise and message loss change the observations, the lag the positions, the failure rate
    the living agents."""
    import ast
    import subprocess
    import sys

    code = (
        "import numpy as np, swarm_env\n"
        "FAULTS = dict(noise_c=0.01, noise_grad=0.05, failure_rate=0.5, actuation_lag=0.05, message_loss=0.3)\n"
        "def run(seed, **off):\n"
        "    e = swarm_env.parallel_env('paper_2d_swarm', **{**FAULTS, **off})\n"
        "    obs, _ = e.reset(seed=seed)\n"
        "    blocks = [e.obs_layout[k] for k in ('C', 'grad_C', 'link_rel', 'link_C')]\n"
        "    for _ in range(80):\n"
        "        if not e.agents: break\n"
        "        obs, *_ = e.step({a: np.full(2, 0.5) for a in e.agents})\n"
        "    seen = sum(float(np.abs(o[b]).sum()) for o in obs.values() for b in blocks)\n"
        "    return repr((float(e.world.positions.sum()), len(e.agents), seen))\n"
        "calm = dict(failure_rate=0.0)\n"
        "quiet = dict(noise_c=0.0, noise_grad=0.0)\n"
        "lossless = dict(message_loss=0.0)\n"
        "for seed, off in ((7, {}), (8, {}), (7, calm), (7, dict(calm, actuation_lag=0.0)),\n"
        "                  (7, dict(calm, **lossless)), (7, dict(calm, **quiet)), (7, dict(calm, **quiet, **lossless))):\n"
        "    print(run(seed, **off))\n"
    )
    runs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout for _ in range(2)}
    assert len(runs) == 1
    lines = [ast.literal_eval(line) for line in runs.pop().splitlines()]  # (positions sum, living agents, observations)
    faults, seed8, calm, no_lag, noise_only, loss_only, neither = lines
    assert seed8 != faults
    assert calm[1] == 25 > faults[1] > 0  # failures
    assert no_lag[0] != calm[0]  # the lag
    assert noise_only[2] != neither[2]  # sensor noise
    assert loss_only[2] != neither[2]  # message loss
