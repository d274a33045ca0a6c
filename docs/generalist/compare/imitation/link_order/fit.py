"""Do labelled link slots let the network fit the teachers on its own states?
``python fit.py [STEPS] [STUDENT] [NETS]`` from a clone collects ``STEPS`` (default 1,000) steps
of the imitation mixture ``generalist_2d_long100`` stepped by the policy ``STUDENT`` (seed 777),
every living agent's state labelled by its teacher, and 300 more steps the same way for a
held-out set (seed 778). Then it fits a copy of ``STUDENT``'s network per entry of ``NETS``
(comma-separated: ``as_is``, or ``link_order`` for :func:`agents.encoders.with_link_order`'s copy,
which starts acting exactly as ``STUDENT``) to the first set for 15 passes
(Adam at 1e-3, as ``agents.imitation``), and every 5 passes prints each world group's mean
squared action error on the held-out set.

The defaults are the run of ``fit.log``: ``STUDENT`` the imitation model shipped before
``link_order`` (seed 2 of ``../unordered/``, ``pretrained:generalist_2d`` when it ran), ``NETS``
``as_is,link_order`` (printed as ``shipped`` and ``link_order``)."""

import json
import sys

import numpy as np

from agents import imitation
from agents.encoders import with_link_order
from agents.runs import set_threads, world_overrides
from agents.safe_policy import load_network
from agents.warm_start import policy_directory, trained_config

set_threads(2)
steps = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
spec = sys.argv[2] if len(sys.argv) > 2 else "ppo:docs/generalist/compare/imitation/unordered/seed_2@last"
names = (sys.argv[3] if len(sys.argv) > 3 else "as_is,link_order").split(",")
config = trained_config(spec)
env_kwargs, overrides = config["env_kwargs"], world_overrides(config)
student, _ = load_network(policy_directory(spec))
train = imitation.collect("generalist_2d_long100", env_kwargs, overrides, steps, seed=777, student=student,
                          start="pretrained:generalist_2d_stage2")
held = imitation.collect("generalist_2d_long100", env_kwargs, overrides, 300, seed=778, student=student,
                         start="pretrained:generalist_2d_stage2")


def network(name):
    policy = load_network(policy_directory(spec))[0]
    return with_link_order(policy) if name == "link_order" else policy


def by_group(policy):
    err = np.mean((imitation.mean_action(policy, held.obs) - held.actions) ** 2, axis=1)
    out = {n: round(float(err[held.groups == g].mean()), 4) for g, n in enumerate(held.group_names)}
    return {"all": round(float(err.mean()), 4)} | dict(sorted(out.items()))


print(json.dumps({"samples": len(train.obs), "held_out": len(held.obs)}), flush=True)
for name in names:
    policy, label = network(name), "shipped" if name == "as_is" and len(sys.argv) <= 2 else name
    print(json.dumps({"net": label, "passes": 0, "held_out": by_group(policy)}), flush=True)
    for k in range(3):
        imitation.fit(policy, train, epochs=5, learning_rate=1e-3, seed=k)
        print(json.dumps({"net": label, "passes": 5 * (k + 1), "held_out": by_group(policy)}), flush=True)
