"""Policy directories that load without pickle: weights (safetensors) plus JSON.

A learned policy is shared as a directory:

| file | content |
| --- | --- |
| ``policy.json`` | the format tag, the algorithm and policy class, the observation and action spaces, the network's keyword arguments (``net_arch``, the encoder and its observation layout), the observation normalisation statistics, and the SHA-256 of the weights |
| ``policy.safetensors`` | the policy network's tensors (``safetensors``: a JSON header and raw arrays; reading it runs no code) |
| ``config.json`` | the training run's configuration (scenario, frame, action scale, memory, shield margin, ...) |

:func:`load_network` builds the network from ``policy.json`` alone (classes from the fixed
:data:`POLICY_CLASSES` and :data:`EXTRACTOR_CLASSES`, never from a name in the file) and fills it
from ``policy.safetensors``; it never opens any other file of the directory, and never unpickles.
:func:`agents.policies.load_policy` wraps it as a world policy. A directory that holds only SB3's ``*.zip`` (whose entries are cloudpickled) and ``*.pkl`` files
is refused with the command that converts it.

:func:`convert_sb3_run` (``swarm-env convert-policy DIR``) is the one place that reads those
files: it runs pickle, so it is for files you trust, and it says so.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

FORMAT = "swarm_env.policy/1"
POLICY_FILE, WEIGHTS_FILE = "policy.json", "policy.safetensors"
#: the name a ``policy.json`` gives sb3-contrib's LSTM policy (loaded only with sb3-contrib installed)
RECURRENT_POLICY = "RecurrentActorCriticPolicy"
PICKLE_WARNING = (
    "convert-policy loads SB3's zip (cloudpickled entries) and VecNormalize's pkl with pickle, which can run "
    "arbitrary code: convert only files you trust"
)


class UnsafePolicyError(ValueError):
    """A policy directory that could only be loaded by unpickling, or whose files are not what
    ``policy.json`` says."""


def _space_json(space: Any) -> dict[str, Any]:
    def finite_or_none(a: np.ndarray) -> list:
        return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, dtype=np.float64).ravel()]

    return {"type": "Box", "shape": list(space.shape), "dtype": str(space.dtype),
            "low": finite_or_none(space.low), "high": finite_or_none(space.high)}


def _space(spec: Mapping[str, Any], what: str) -> Any:
    import gymnasium

    if spec.get("type") != "Box":
        raise UnsafePolicyError(f"policy.json: {what} must be a Box, got {spec.get('type')!r}")
    shape = tuple(int(s) for s in spec["shape"])
    dtype = np.dtype(spec["dtype"])

    def arr(values: list, fill: float) -> np.ndarray:
        return np.array([fill if v is None else v for v in values], dtype=dtype).reshape(shape)

    return gymnasium.spaces.Box(arr(spec["low"], -np.inf), arr(spec["high"], np.inf), shape=shape, dtype=dtype)


def _classes() -> tuple[dict[str, type], dict[str, type]]:
    """The only classes a ``policy.json`` may name: SB3's PPO and SAC policies, ours, our encoder,
    and sb3-contrib's recurrent PPO policy when sb3-contrib is installed."""
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.sac.policies import SACPolicy

    from agents.encoders import SwarmFeatures, SwarmPolicy

    policies = {"ActorCriticPolicy": ActorCriticPolicy, "SwarmPolicy": SwarmPolicy, "SACPolicy": SACPolicy}
    try:
        from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
    except ImportError:
        pass
    else:
        policies[RECURRENT_POLICY] = RecurrentActorCriticPolicy
    return policies, {"SwarmFeatures": SwarmFeatures}


def file_sha256(path: Path) -> str:
    """The SHA-256 of the file at ``path``, in hex (what ``policy.json`` records of its weights)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _sort_aliases(path: Path) -> None:
    """Rewrite the safetensors header of ``path`` with its ``__metadata__`` (the aliases of shared
    tensors that ``save_model`` left out) in sorted order. ``save_model`` writes them in an order
    that changes from run to run, so the same tensors gave files of different SHA-256; sorted,
    the same network is the same file. The header keeps its length (padded with spaces, as the
    format pads it), so the tensor data and its offsets are untouched."""
    raw = path.read_bytes()
    size = int.from_bytes(raw[:8], "little")
    header = json.loads(raw[8:8 + size])
    if "__metadata__" not in header:
        return
    header["__metadata__"] = dict(sorted(header["__metadata__"].items()))
    text = json.dumps(header, separators=(",", ":")).encode()
    if len(text) > size:  # never longer than the same entries in another order; kept as written if so
        return
    path.write_bytes(raw[:8] + text.ljust(size, b" ") + raw[8 + size:])


def export_policy(policy: Any, out: str | Path, normalisation: Mapping[str, Any] | None, algo: str = "ppo") -> Path:
    """Write ``policy`` (an SB3 PPO or SAC policy) as ``policy.json`` + ``policy.safetensors``
    into ``out``; ``normalisation`` is ``{"obs_mean", "obs_var", "clip_obs", "epsilon"}`` or None."""
    from safetensors.torch import save_model

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = {cls: name for name, cls in _classes()[0].items()}
    if type(policy) not in names:
        raise TypeError(f"export_policy exports {', '.join(names.values())}, got {type(policy).__name__}")
    kwargs = network_kwargs(policy)
    save_model(policy, str(out / WEIGHTS_FILE))  # shared tensors (the extractor's aliases) once
    _sort_aliases(out / WEIGHTS_FILE)
    norm = None
    if normalisation is not None:
        norm = {"obs_mean": np.asarray(normalisation["obs_mean"], dtype=np.float64).tolist(),
                "obs_var": np.asarray(normalisation["obs_var"], dtype=np.float64).tolist(),
                "clip_obs": float(normalisation["clip_obs"]), "epsilon": float(normalisation["epsilon"])}
    meta = {
        "format": FORMAT,
        "algo": algo,
        "policy_class": names[type(policy)],
        "observation_space": _space_json(policy.observation_space),
        "action_space": _space_json(policy.action_space),
        "policy_kwargs": kwargs,
        "normalisation": norm,
        "weights": WEIGHTS_FILE,
        "weights_sha256": file_sha256(out / WEIGHTS_FILE),
    }
    (out / POLICY_FILE).write_text(json.dumps(meta, indent=1) + "\n")
    return out / POLICY_FILE


def network_kwargs(policy: Any) -> dict[str, Any]:
    """The keyword arguments that rebuild ``policy``'s network (``policy.json``'s ``policy_kwargs``,
    as JSON): ``net_arch``, the LSTM's sizes, ``log_std_init``, and the swarm encoder with its layout."""
    from agents.encoders import SwarmFeatures

    kwargs: dict[str, Any] = {"net_arch": policy.net_arch}
    if type(policy).__name__ == RECURRENT_POLICY:
        kwargs |= {"lstm_hidden_size": policy.lstm_hidden_state_shape[-1], "n_lstm_layers": policy.lstm_actor.num_layers,
                   "shared_lstm": policy.shared_lstm, "enable_critic_lstm": policy.enable_critic_lstm}
    if hasattr(policy, "log_std_init"):
        kwargs["log_std_init"] = float(policy.log_std_init)
    if isinstance(policy.features_extractor, SwarmFeatures):
        fx = policy.features_extractor
        kwargs["features_extractor_class"] = "SwarmFeatures"
        kwargs["features_extractor_kwargs"] = fx.init_kwargs()
    return kwargs


def normalisation_of(venv: Any) -> dict[str, Any] | None:
    """The observation statistics of an SB3 ``VecNormalize`` (None without one, or when it does
    not normalise observations), as :func:`export_policy` takes them."""
    if venv is None or not getattr(venv, "norm_obs", False):
        return None
    return {"obs_mean": venv.obs_rms.mean, "obs_var": venv.obs_rms.var, "clip_obs": venv.clip_obs, "epsilon": venv.epsilon}


def has_safe_policy(directory: str | Path) -> bool:
    return (Path(directory) / POLICY_FILE).is_file()


def build_network(meta: Mapping[str, Any], source: str | Path = POLICY_FILE) -> Any:
    """The SB3 policy network a ``policy.json`` (``meta``, read from ``source``) describes, with
    freshly initialised weights: only the classes :func:`_classes` names are built, and
    ``UnsafePolicyError`` names any other. :func:`load_network` loads the weights into it."""
    policies, extractors = _classes()
    if meta.get("policy_class") == RECURRENT_POLICY and RECURRENT_POLICY not in policies:
        raise UnsafePolicyError(f"{source} is a recurrent policy, which needs sb3-contrib: pip install 'swarm-env[recurrent]'")
    if meta.get("policy_class") not in policies:
        raise UnsafePolicyError(f"{source}: policy_class must be one of {sorted(policies)}, got {meta.get('policy_class')!r}")
    kwargs = dict(meta["policy_kwargs"])
    if "features_extractor_class" in kwargs:
        name = kwargs["features_extractor_class"]
        if name not in extractors:
            raise UnsafePolicyError(f"{source}: features_extractor_class must be one of {sorted(extractors)}, got {name!r}")
        kwargs["features_extractor_class"] = extractors[name]
    return policies[meta["policy_class"]](
        _space(meta["observation_space"], "observation_space"), _space(meta["action_space"], "action_space"),
        lambda _: 0.0, **kwargs,
    )


def load_network(directory: str | Path) -> tuple[Any, dict[str, Any] | None]:
    """The SB3 policy network of a policy directory and its normalisation statistics (or None),
    from ``policy.json`` and ``policy.safetensors`` only. ``UnsafePolicyError`` names what is
    wrong (no ``policy.json``: the pickled files and the conversion command)."""
    import torch
    from safetensors import SafetensorError
    from safetensors.torch import load_model

    d = Path(directory)
    meta_path = d / POLICY_FILE
    if not meta_path.is_file():
        pickled = sorted(p.name for p in d.glob("*") if p.suffix in (".zip", ".pkl", ".pt", ".pth"))
        found = f"it holds {', '.join(pickled)}, which load only by unpickling" if pickled else "it holds no policy"
        raise UnsafePolicyError(
            f"{d} has no {POLICY_FILE}: {found}. Policies load from weights + JSON only; convert a run you trust "
            f"with: swarm-env convert-policy {d}"
        )
    try:
        meta = json.loads(meta_path.read_text())
    except json.JSONDecodeError as exc:
        raise UnsafePolicyError(f"{meta_path} is not JSON: {exc}") from exc
    if meta.get("format") != FORMAT:
        raise UnsafePolicyError(f"{meta_path}: format must be {FORMAT!r}, got {meta.get('format')!r}")
    if meta.get("weights") != WEIGHTS_FILE:
        raise UnsafePolicyError(f"{meta_path}: weights must be {WEIGHTS_FILE!r} (safetensors), got {meta.get('weights')!r}")
    weights = d / WEIGHTS_FILE
    if not weights.is_file():
        raise UnsafePolicyError(f"{weights} is missing")
    if file_sha256(weights) != meta.get("weights_sha256"):
        raise UnsafePolicyError(f"{weights} does not match the SHA-256 in {meta_path}: the weights were changed or replaced")
    policy = build_network(meta, meta_path)
    try:
        load_model(policy, str(weights), strict=True)
    except (SafetensorError, OSError) as exc:
        raise UnsafePolicyError(f"{weights} is not a safetensors file ({exc})") from exc
    except RuntimeError as exc:
        raise UnsafePolicyError(f"{weights} does not fit the network {meta_path} describes: {exc}") from exc
    policy.set_training_mode(False)
    policy.to(torch.device("cpu"))
    return policy, meta.get("normalisation")


def model_files(directory: str | Path, which: str = "best") -> tuple[Path, Path]:
    """The SB3 model and ``VecNormalize`` files of a run (what :func:`convert_sb3_run` reads):
    ``which`` is ``"best"`` (falls back to the last model when no evaluation has run) or ``"last"``."""
    d = Path(directory)
    if which == "best" and (d / "best_model.zip").is_file():
        return d / "best_model.zip", d / "best_vecnormalize.pkl"
    if which not in ("best", "last"):
        raise ValueError(f"which must be 'best' or 'last', got {which!r}")
    if not (d / "model.zip").is_file():
        raise FileNotFoundError(f"no model.zip or best_model.zip in {d}")
    return d / "model.zip", d / "vecnormalize.pkl"


# ------------------------------------------------------------------------ conversion (pickle)
def convert_sb3_run(directory: str | Path, out: str | Path | None = None, which: str = "best") -> Path:
    """Convert the SB3 run in ``directory`` (its ``best_model.zip`` or ``model.zip`` and the
    ``VecNormalize`` pkl) to ``policy.json`` + ``policy.safetensors`` in ``out`` (default: the
    same directory), copying ``config.json``. **Runs pickle**: for trusted files only."""
    import pickle
    import shutil

    from stable_baselines3 import PPO, SAC

    from agents.runs import run_config

    src = Path(directory)
    config = run_config(src)
    algo = config.get("algo", "ppo")
    if algo not in ("ppo", "sac"):
        raise ValueError(f"convert-policy converts SB3 PPO and SAC runs; {src} is {algo!r}")
    model_path, norm_path = model_files(src, which)
    warnings.warn(PICKLE_WARNING, UserWarning, stacklevel=2)  # just before anything is unpickled
    model = {"ppo": PPO, "sac": SAC}[algo].load(model_path, device="cpu")
    norm = None
    if norm_path.is_file():
        with open(norm_path, "rb") as fh:
            norm = normalisation_of(pickle.load(fh))
    dst = src if out is None else Path(out)
    dst.mkdir(parents=True, exist_ok=True)
    if dst.resolve() != src.resolve():
        shutil.copy(src / "config.json", dst / "config.json")
    export_policy(model.policy, dst, norm, algo)
    return dst


def convert_main(argv: list[str] | None = None) -> int:
    """``swarm-env convert-policy DIR [--out OUT] [--which best|last]``."""
    import argparse

    p = argparse.ArgumentParser(prog="swarm-env convert-policy", description=f"Convert an SB3 run to weights + JSON. {PICKLE_WARNING}.")
    p.add_argument("directory", help="an SB3 training run (config.json, best_model.zip / model.zip, *.pkl)")
    p.add_argument("--out", default=None, help="where to write policy.json and policy.safetensors (default: DIR)")
    p.add_argument("--which", choices=("best", "last"), default="best")
    args = p.parse_args(argv)
    if not (Path(args.directory) / "config.json").is_file():
        p.error(f"argument directory: no config.json in {args.directory!r} (is it a training output directory?)")
    try:
        dst = convert_sb3_run(args.directory, args.out, args.which)
    except (FileNotFoundError, ValueError) as exc:  # no SB3 files there, or not an SB3 PPO/SAC run
        p.error(f"argument directory: {exc}")
    print(f"wrote {dst / POLICY_FILE} and {dst / WEIGHTS_FILE}")
    return 0
