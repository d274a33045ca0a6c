"""Policies load from weights + JSON and never unpickle; the shipped ones load from the package."""

from __future__ import annotations

import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from agents import pretrained
from agents.backends import make_any_policy
from agents.safe_policy import UnsafePolicyError, load_network
from swarm_env.scenarios import make_config
from swarm_env.world import World


class _Payload:
    """Unpickling this runs ``Path.touch`` on the marker: the proof that pickle ran."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (self.marker,))


def _plant(path: Path, marker: Path) -> None:
    path.write_bytes(pickle.dumps(_Payload(marker)))


@pytest.fixture
def shipped(tmp_path) -> Path:
    d = tmp_path / "policy"
    shutil.copytree(pretrained.directory("deepsets_2d_swarm"), d)
    return d


def test_a_directory_of_pickles_is_refused_with_the_conversion_command_and_runs_nothing(tmp_path, shipped):
    """An SB3-style run (best_model.zip with a pickled entry, best_vecnormalize.pkl) and no
    policy.json: loading names the files and ``swarm-env convert-policy``; the payloads never run."""
    marker = tmp_path / "pwned"
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(shipped / "config.json", run / "config.json")
    _plant(run / "best_vecnormalize.pkl", marker)
    with zipfile.ZipFile(run / "best_model.zip", "w") as z:
        z.writestr("data", pickle.dumps(_Payload(marker)))
    world = World(make_config("paper_2d_swarm"), num_envs=1)
    with pytest.raises(UnsafePolicyError, match=r"best_model\.zip, best_vecnormalize\.pkl, which load only by unpickling.*swarm-env convert-policy"):
        make_any_policy(f"ppo:{run}", world)
    assert not marker.exists()


def test_weights_replaced_by_a_pickle_are_refused_and_run_nothing(tmp_path, shipped):
    """The safetensors file swapped for a pickle payload: the SHA-256 in policy.json catches it;
    with the hash forged too, safetensors refuses the file. The payload never runs."""
    marker = tmp_path / "pwned"
    _plant(shipped / "policy.safetensors", marker)
    with pytest.raises(UnsafePolicyError, match="does not match the SHA-256"):
        load_network(shipped)
    import hashlib

    meta = json.loads((shipped / "policy.json").read_text())
    meta["weights_sha256"] = hashlib.sha256((shipped / "policy.safetensors").read_bytes()).hexdigest()
    (shipped / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(UnsafePolicyError, match="is not a safetensors file"):
        load_network(shipped)
    assert not marker.exists()


def test_policy_json_cannot_name_other_files_or_classes(shipped):
    meta = json.loads((shipped / "policy.json").read_text())
    for key, value, words in (("weights", "best_vecnormalize.pkl", "weights must be 'policy.safetensors'"),
                              ("policy_class", "os.system", "policy_class must be one of"),
                              ("format", "sb3", "format must be")):
        bad = dict(meta, **{key: value})
        (shipped / "policy.json").write_text(json.dumps(bad))
        with pytest.raises(UnsafePolicyError, match=words):
            load_network(shipped)


def test_every_shipped_policy_loads_from_the_package_without_pickle(monkeypatch):
    """pickle.load / loads are made to fail while each pretrained policy loads (the world, whose
    compiled kernels numba caches with pickle, is built before): every one loads and acts."""
    def refuse(*_a, **_k):
        raise AssertionError("pickle was called")

    for name in pretrained.names():
        d = pretrained.directory(name)
        assert d.is_relative_to(Path(pretrained.__file__).parent)
        config = json.loads((d / "config.json").read_text())
        extra = {"observe_flow": True} if config["world_overrides"].get("observe_flow") else {}
        observe = config["world_overrides"].get("observe", "full")
        world = World(make_config(config["scenario"], observe=observe, **extra), num_envs=1)
        world.reset(seed=0)
        obs = world.observe()
        with monkeypatch.context() as m:
            m.setattr(pickle, "load", refuse)
            m.setattr(pickle, "loads", refuse)
            policy = make_any_policy(f"pretrained:{name}", world)
        action = policy.act_batch(obs)
        assert action.shape == (1, world.n_agents, world.config.dim) and np.isfinite(action).all() and np.abs(action).max() > 0


def test_convert_policy_round_trips_a_trained_run_and_warns(tmp_path):
    """A tiny SB3 run, trained here: its zip + pkl convert (with the pickle warning) to weights +
    JSON whose actions equal the SB3 model's own, bit for bit."""
    from stable_baselines3 import PPO

    from agents.policies import LearnedPolicy, load_policy
    from agents.safe_policy import convert_sb3_run
    from agents.train import train

    run = tmp_path / "run"
    train("paper_2d_single", total_steps=256, num_envs=2, out=str(run), eval_every=10**9, eval_episodes=1, progress_bar=False,
          hyperparams={"n_steps": 64, "batch_size": 64, "encoder": "mlp"})
    (run / "policy.json").unlink()
    with pytest.warns(UserWarning, match="pickle"):
        convert_sb3_run(run, tmp_path / "converted", which="last")
    world = World(make_config("paper_2d_single"), num_envs=2)
    world.reset(seed=3)
    obs = world.observe()
    config = json.loads((run / "config.json").read_text())
    with open(run / "vecnormalize.pkl", "rb") as fh:
        norm = pickle.load(fh)  # the run was made by this test: trusted
    ours = LearnedPolicy(PPO.load(run / "model.zip", device="cpu"), world.layout, frame=config["env_kwargs"]["frame"],
                         action_scale=config["env_kwargs"]["action_scale"], obs_mean=norm.obs_rms.mean,
                         obs_var=norm.obs_rms.var, clip_obs=norm.clip_obs, epsilon=norm.epsilon)
    converted = load_policy(tmp_path / "converted", world.layout)
    np.testing.assert_array_equal(converted.act_batch(obs), ours.act_batch(obs))


def test_pretrained_listing_names_every_policy(capsys):
    from swarm_cli import main

    assert main(["pretrained"]) == 0
    out = capsys.readouterr().out
    for name in pretrained.names():
        assert f"pretrained:{name}" in out
    with pytest.raises(ValueError, match="unknown pretrained policy 'nope'"):
        pretrained.directory("nope")


def test_convert_policy_refuses_a_directory_without_sb3_files(tmp_path, shipped, capsys):
    """A folder with a config.json but no model.zip: exit 2 naming what is missing, no traceback."""
    from swarm_cli import main

    with pytest.raises(SystemExit) as exc:
        main(["convert-policy", str(shipped)])
    assert exc.value.code == 2
    assert "no model.zip or best_model.zip" in capsys.readouterr().err


def test_a_wider_swarm_encoder_exports_and_loads_with_its_width(tmp_path):
    """``hidden`` (the entity encoder's width) is part of the network: a policy built wider than the
    default exports a ``policy.json`` that rebuilds it, and the loaded network acts as it did."""
    import json

    import torch

    from agents import pretrained
    from agents.safe_policy import build_network, export_policy, load_network

    meta = json.loads((pretrained.directory("generalist_2d_stage2") / "policy.json").read_text())
    kwargs = dict(meta["policy_kwargs"])
    kwargs["features_extractor_kwargs"] = {**kwargs["features_extractor_kwargs"], "hidden": 48}
    torch.manual_seed(0)
    wide = build_network(meta | {"policy_kwargs": kwargs})
    export_policy(wide, tmp_path / "wide", None, "ppo")
    written = json.loads((tmp_path / "wide" / "policy.json").read_text())
    assert written["policy_kwargs"]["features_extractor_kwargs"]["hidden"] == 48
    loaded, _ = load_network(tmp_path / "wide")
    obs = torch.as_tensor(np.random.default_rng(0).normal(size=(16, wide.observation_space.shape[0])), dtype=torch.float32)
    wide.set_training_mode(False)
    with torch.no_grad():
        np.testing.assert_array_equal(loaded.get_distribution(obs).distribution.mean.numpy(),
                                      wide.get_distribution(obs).distribution.mean.numpy())
    # the default width is not written, so the shipped exports read as they did
    assert "hidden" not in meta["policy_kwargs"]["features_extractor_kwargs"]


def test_the_same_network_exports_to_the_same_file(tmp_path):
    """``save_model`` lists the aliases of shared tensors in an order that changes from run to run;
    the export sorts them, so two exports of one network are one file (same SHA-256), which loads."""
    import subprocess
    import sys

    from agents.safe_policy import file_sha256, load_network

    script = ("import sys; from agents.safe_policy import load_network, export_policy; "
              "from agents.warm_start import policy_directory; "
              "p, _ = load_network(policy_directory('pretrained:generalist_2d_stage2')); "
              "export_policy(p, sys.argv[1], None, 'ppo')")
    for name in ("a", "b", "c"):  # separate interpreters: the order changed between processes
        subprocess.run([sys.executable, "-c", script, str(tmp_path / name)], check=True)
    shas = {file_sha256(tmp_path / name / "policy.safetensors") for name in ("a", "b", "c")}
    assert len(shas) == 1
    load_network(tmp_path / "a")
