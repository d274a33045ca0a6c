"""Can the network fit the teachers' labels at all? ``python fit_capacity.py`` from a clone
collects 1,500 steps of the imitation mixture ``generalist_2d_long100`` stepped by the teachers
(seed 11, a seed no fit used), then fits ``pretrained:generalist_2d_imitation`` (shipped as ``generalist_2d`` when it ran) to them for 20 more passes
and prints the mean squared action error of each world group every 5 passes (the figures of
``fit_by_group.md``)."""

import numpy as np

from agents import imitation
from agents.runs import world_overrides
from agents.safe_policy import load_network
from agents.warm_start import policy_directory, trained_config

spec = "pretrained:generalist_2d_imitation"
config = trained_config(spec)
train = imitation.collect("generalist_2d_long100", config["env_kwargs"], world_overrides(config), 1500, seed=11,
                          start="pretrained:generalist_2d_stage2")
policy, _ = load_network(policy_directory(spec))
def by_group():
    err = np.mean((imitation.mean_action(policy, train.obs) - train.actions) ** 2, axis=1)
    return {n: round(float(err[train.groups == g].mean()), 4) for g, n in enumerate(train.group_names)}
print("samples", len(train.obs), "start", by_group(), flush=True)
for k in range(4):  # 5 passes at a time
    imitation.fit(policy, train, epochs=5, batch_size=4096, learning_rate=1e-3, seed=k)
    print("after", 5 * (k + 1), by_group(), flush=True)
