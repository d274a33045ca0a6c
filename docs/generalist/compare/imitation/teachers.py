"""The teachers of :mod:`agents.imitation`, measured: each scripted law behind the separation shield
on the validation worlds of the 2D generalist (4 episodes each, the runs' validation seeds, never
the benchmark's). ``python teachers.py snake+shield gradient-tangent+shield`` from a clone prints
one column per policy (``teachers.md`` holds its output); ``python teachers.py --3d SPEC...`` does
the same on the 3D generalist's validation worlds (``teachers_3d.md``)."""

import sys

from agents import pretrained
from agents.backends import make_any_policy
from agents.runs import run_config
from agents.world_mix import evaluate_mixture
from swarm_env.world import World

three_d = sys.argv[1:2] == ["--3d"]
specs = sys.argv[2:] if three_d else sys.argv[1:]
config = {**run_config(pretrained.directory("generalist_3d_stage1" if three_d else "generalist_2d")), "eval_episodes": 4}
rows = {spec: evaluate_mixture(lambda wc, spec=spec: make_any_policy(spec, World(wc, 1)), config) for spec in specs}
labels = [k.removesuffix("/mean_error") for k in next(iter(rows.values())) if k.endswith("/mean_error")]
print("| world | " + " | ".join(f"`{s}`: mean error, collisions from step 5" for s in rows) + " |")
print("| --- |" + " --- |" * len(rows))
for label in labels:
    print(f"| `{label}` | " + " | ".join(f"{100 * r[label + '/mean_error']:.2f}%, {r[label + '/collisions_after_5']:.1f}"
                                        for r in rows.values()) + " |")
print("| log-error score | " + " | ".join(f"{r['log_error_score']:.3f}" for r in rows.values()) + " |")
