"""How well a fitted policy matches its teachers, world group by world group: ``python
fit_by_group.py pretrained:generalist_2d 1000`` from a clone steps the imitation mixture's worlds
1,000 steps by the policy (seed 777, a seed no fit used), labels every living agent's state with
its teacher's command (:func:`agents.imitation.collect`), and prints the mean squared action error
of each group (:func:`agents.imitation.group_name`), as in ``fit_by_group.md``."""

import sys

import numpy as np

from agents import imitation
from agents.runs import world_overrides
from agents.safe_policy import load_network
from agents.warm_start import policy_directory, trained_config

spec = sys.argv[1]
config = trained_config(spec)
policy, _ = load_network(policy_directory(spec))
demos = imitation.collect("generalist_2d_long100", config["env_kwargs"], world_overrides(config), int(sys.argv[2]), seed=777,
                          student=policy, start="pretrained:generalist_2d_stage2")
err = np.mean((imitation.mean_action(policy, demos.obs) - demos.actions) ** 2, axis=1)
print("| group | teacher | samples | mean squared action error |")
print("| --- | --- | --- | --- |")
for g, name in sorted(enumerate(demos.group_names), key=lambda x: x[1]):
    m = demos.groups == g
    label, _, n = name.partition("@")
    print(f"| `{name}` | `{imitation.teacher_spec(label, int(n))}` | {int(m.sum()):,} | {err[m].mean():.4f} |")
