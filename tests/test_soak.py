"""A short soak, pickling, and running under SB3's SubprocVecEnv."""

import pickle

import cloudpickle
import numpy as np

import swarm_env
from benchmarks.soak import soak


def test_short_soak_stays_finite_and_flat():
    result = soak(total_steps=2600, num_envs=8)
    assert result["non_finite"] == 0
    mem = result["memory_bytes_after_blocks"]
    assert mem[-1] - mem[1] < 2_000_000  # no growth beyond noise after the first block


def _run(env, steps=20):
    out = []
    for _ in range(steps):
        obs, *_ = env.step({a: np.full(env.config.dim, 0.3) for a in env.agents})
        out.append(np.stack(list(obs.values())))
    return np.array(out)


def test_envs_pickle_and_continue_identically():
    """A pickled copy (pickle and cloudpickle) continues exactly as the original env does from
    the same state: same observations, including the lossy links' random draws."""
    env = swarm_env.parallel_env("paper_2d_swarm_lossy")
    env.reset(seed=3)
    _run(env, 5)
    copies = [loads(dumps(env)) for dumps, loads in ((cloudpickle.dumps, cloudpickle.loads), (pickle.dumps, pickle.loads))]
    original = _run(env)
    ages = original[..., env.obs_layout["link_age"]]
    assert ages.max() >= 2 and (ages == 0).any()  # messages were lost and received: the generator ran
    for copy in copies:
        assert copy.world is not env.world
        np.testing.assert_array_equal(_run(copy), original)


def test_central_env_under_subproc_vec_env():
    import gymnasium
    from stable_baselines3.common.vec_env import SubprocVecEnv

    fns = [lambda: gymnasium.make("swarm_env:swarm_env/BoundaryCentral-v3", scenario="paper_2d_sparsing", max_cycles=5) for _ in range(2)]
    venv = SubprocVecEnv(fns, start_method="spawn")
    try:
        venv.seed(1)
        obs = venv.reset()
        assert obs.shape == (2, 4 * 18)
        dones = []
        for _ in range(5):
            obs, rew, done, info = venv.step(np.zeros((2, 8), np.float32))
            dones.append(done.copy())
        assert not np.any(dones[:4]) and dones[4].all()
        assert "terminal_observation" in info[0] and info[0]["TimeLimit.truncated"]
    finally:
        venv.close()
