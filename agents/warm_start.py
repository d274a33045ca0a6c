"""Start a run from a trained policy's weights: ``swarm-env train --warm-start SPEC``.

A warm start is a new run (its own seed, mixture, reward, learning rate and step budget) whose
network starts from a saved policy instead of a random draw. ``SPEC`` names the policy as the
evaluation commands do, and it is read from weights plus JSON only (:mod:`agents.safe_policy`),
so a shipped model can be trained further without its pickled ``model.zip``:

| spec | policy read |
| --- | --- |
| ``pretrained:NAME`` | the package's ``agents/pretrained/NAME`` |
| ``ppo:DIR`` | the run's best model (``DIR/policy.json``) |
| ``ppo:DIR@last`` | the run's final model (``DIR/last/policy.json``) |

What carries over and what does not:

| part | from the policy | fresh |
| --- | --- | --- |
| actor and critic weights, the encoder, ``log_std`` | yes | |
| observation normalisation (MLP encoder) | yes, as the run's starting statistics (weighted as 1 M samples) | |
| reward normalisation, the optimiser's moments, the step count | | yes: SB3's zip holds them, and it loads only by unpickling |

The run's ``config.json`` records the spec and the SHA-256 of the weights it started from
(``warm_start``); a policy whose network differs from the run's (algorithm, observation or
action layout, encoder, ``net_arch``) is refused by name before any step is taken.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from agents.runs import LAST_SUFFIX
from agents.safe_policy import POLICY_FILE, network_kwargs

#: the loaded observation statistics count as this many samples when the run updates them, so
#: the first rollouts move them slowly (the file does not record how many they came from)
OBS_STATISTICS_WEIGHT = 1e6


class WarmStartError(ValueError):
    """A warm-start policy whose network, spaces, normalisation or weights do not fit the run."""


def policy_directory(spec: str) -> Path:
    """The policy directory that ``spec`` (see the module table) names; ``ValueError`` naming
    what was wrong and the forms expected."""
    prefix, sep, rest = str(spec).partition(":")
    if prefix == "pretrained" and sep:
        from agents import pretrained

        return pretrained.directory(rest)
    if prefix == "ppo" and sep and rest:
        run = Path(rest.removesuffix(LAST_SUFFIX))
        directory = run / "last" if rest.endswith(LAST_SUFFIX) else run
        if not (directory / POLICY_FILE).is_file():
            raise ValueError(f"warm start {spec!r}: no {POLICY_FILE} in {str(directory)!r}")
        return directory
    raise ValueError(f"warm start {spec!r}: expected pretrained:NAME, ppo:DIR or ppo:DIR@last (a PPO policy)")


def checked_warm_start(spec: str | None) -> dict[str, str] | None:
    """The ``warm_start`` record of ``config.json`` for ``spec`` (None: a random start):
    ``{"policy": spec, "weights_sha256": ...}``; ``ValueError`` if ``spec`` names no PPO policy,
    or one whose ``policy.json`` or weights are not what they should be."""
    if spec is None:
        return None
    import json

    from agents.safe_policy import WEIGHTS_FILE, file_sha256

    directory = policy_directory(spec)
    try:
        meta = json.loads((directory / POLICY_FILE).read_text())
        sha = str(meta["weights_sha256"])
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"warm start {spec!r}: {directory / POLICY_FILE} is not a policy.json with weights_sha256 ({exc!r})") from exc
    if meta.get("algo") != "ppo":
        raise ValueError(f"warm start {spec!r}: a warm start takes a PPO policy, got algo {meta.get('algo')!r}")
    weights = directory / WEIGHTS_FILE
    if not weights.is_file() or file_sha256(weights) != sha:
        raise ValueError(f"warm start {spec!r}: {weights} is missing or does not match the SHA-256 in its {POLICY_FILE}")
    return {"policy": str(spec), "weights_sha256": sha}


#: the env settings that give an action and an observation their meaning, compared with the
#: policy's training run when its ``config.json`` is there (the shapes alone do not show them)
MEANING_KEYS: dict[str, Any] = {"frame": None, "action_scale": None, "action_power": 1.0, "history": None}


def trained_config(spec: str) -> dict[str, Any] | None:
    """The ``config.json`` of the run that trained ``spec``'s policy (beside it, or above it for
    ``DIR/last``), or None without one."""
    import json

    directory = policy_directory(spec)
    for path in (directory / "config.json", directory.parent / "config.json"):  # DIR/last: the run's is above
        if path.is_file():
            return json.loads(path.read_text())
    return None


def _trained_env_kwargs(spec: str) -> dict[str, Any] | None:
    """The ``env_kwargs`` of the run that trained ``spec``'s policy, or None without its config."""
    config = trained_config(spec)
    return None if config is None else dict(config.get("env_kwargs") or {})


def warm_start(model: Any, venv: Any, record: dict[str, str], env_kwargs: dict[str, Any] | None = None) -> None:
    """Load the policy of ``record`` (:func:`checked_warm_start`) into the fresh ``model`` and,
    when ``venv`` (a ``VecNormalize``) normalises observations, its statistics into ``venv``.
    ``WarmStartError`` naming the difference when the networks do not match, or when the run's
    ``env_kwargs`` give its actions or observations another meaning (:data:`MEANING_KEYS`) than
    the policy's training run did, before anything changes."""
    import numpy as np

    from agents.safe_policy import load_network

    spec = record["policy"]
    try:
        meta_sha = checked_warm_start(spec)["weights_sha256"]
        loaded, normalisation = load_network(policy_directory(spec))
    except ValueError as exc:  # UnsafePolicyError included
        raise WarmStartError(str(exc)) from exc
    if meta_sha != record["weights_sha256"]:
        raise WarmStartError(f"warm start {spec!r}: its weights changed since the run was configured "
                             f"(SHA-256 {meta_sha[:12]}..., the config records {record['weights_sha256'][:12]}...)")
    if type(loaded) is not type(model.policy):
        raise WarmStartError(f"warm start {spec!r}: the policy's class is {type(loaded).__name__}, "
                             f"the run's is {type(model.policy).__name__}")
    for what in ("observation_space", "action_space"):
        have, want = getattr(loaded, what).shape, getattr(model.policy, what).shape
        if have != want:
            raise WarmStartError(f"warm start {spec!r}: its {what} has shape {have}, the run's has {want}")
    ours, theirs = network_kwargs(model.policy), network_kwargs(loaded)
    ours.pop("log_std_init", None), theirs.pop("log_std_init", None)  # the noise is in the weights
    if ours != theirs:
        diff = sorted(k for k in set(ours) | set(theirs) if ours.get(k) != theirs.get(k))
        raise WarmStartError(f"warm start {spec!r}: its network differs from the run's in {', '.join(diff)} "
                             f"(policy {[theirs.get(k) for k in diff]}, run {[ours.get(k) for k in diff]})")
    trained = _trained_env_kwargs(spec)
    if trained is not None and env_kwargs is not None:
        differ = {k: (trained.get(k, d), env_kwargs.get(k, d)) for k, d in MEANING_KEYS.items()
                  if trained.get(k, d) != env_kwargs.get(k, d)}
        if differ:
            raise WarmStartError(f"warm start {spec!r}: the run's env settings give its actions and observations "
                                 "another meaning than the policy was trained with: "
                                 + ", ".join(f"{k} {ours!r} (policy {theirs!r})" for k, (theirs, ours) in differ.items()))
    norm_obs = bool(getattr(venv, "norm_obs", False))
    if norm_obs != (normalisation is not None):
        have = "normalises" if normalisation is not None else "does not normalise"
        want = "does" if norm_obs else "does not"
        raise WarmStartError(f"warm start {spec!r}: the policy {have} its observations and the run {want}")
    theirs_state, ours_state = loaded.state_dict(), model.policy.state_dict()
    shapes = {k: tuple(v.shape) for k, v in theirs_state.items()}
    if shapes != {k: tuple(v.shape) for k, v in ours_state.items()}:  # checked before any tensor is copied
        raise WarmStartError(f"warm start {spec!r}: its tensors differ from the run's network in names or shapes")
    model.policy.load_state_dict(theirs_state, strict=True)
    if normalisation is not None:
        venv.obs_rms.mean = np.asarray(normalisation["obs_mean"], dtype=np.float64)
        venv.obs_rms.var = np.asarray(normalisation["obs_var"], dtype=np.float64)
        venv.obs_rms.count = OBS_STATISTICS_WEIGHT
