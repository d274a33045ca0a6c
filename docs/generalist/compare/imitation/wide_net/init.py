"""A fresh policy for imitation from scratch, wider than the shipped ones: ``python init.py OUT SEED
[HIDDEN] [PI]`` writes a run directory ``OUT`` (``config.json``, the env settings of
``generalist_2d_stage2``'s run, and ``last/``) holding the stage-2 network's layout with a swarm
encoder ``HIDDEN`` wide (default 64, the shipped 32) and an actor of two layers of ``PI`` (default
256, the shipped 64), initialised from torch's seed ``SEED``: 123,141 parameters, against 20,805.
Then ``python -m agents.imitation --start ppo:OUT@last --rounds 7 --seed SEED --out RUN`` fits it
(``README.md``)."""

import json
import shutil
import sys
from pathlib import Path

import torch

from agents import pretrained
from agents.safe_policy import build_network, export_policy

out, seed = Path(sys.argv[1]), int(sys.argv[2])
hidden, pi = (int(sys.argv[3]) if len(sys.argv) > 3 else 64), (int(sys.argv[4]) if len(sys.argv) > 4 else 256)
src = pretrained.directory("generalist_2d_stage2")
meta = json.loads((src / "policy.json").read_text())
kwargs = dict(meta["policy_kwargs"])
kwargs["net_arch"] = {"pi": [pi, pi], "vf": list(kwargs["net_arch"]["vf"])}
kwargs["features_extractor_kwargs"] = {**kwargs["features_extractor_kwargs"], "hidden": hidden}
torch.manual_seed(seed)
policy = build_network(meta | {"policy_kwargs": kwargs})
out.mkdir(parents=True, exist_ok=True)
shutil.copyfile(src / "config.json", out / "config.json")
export_policy(policy, out / "last", None, "ppo")
print("wrote", out, sum(p.numel() for p in policy.parameters()), "parameters")
