"""The pretrained policies shipped in the package: ``pretrained:NAME`` loads one, anywhere.

Each lives in ``agents/pretrained/NAME/`` as package data: ``policy.json`` and
``policy.safetensors`` (weights plus JSON, loaded without pickle: :mod:`agents.safe_policy`) and
the ``config.json`` of the run that trained it. ``swarm-env pretrained`` lists them with what
they were trained on and their benchmark score (``scores.json`` beside this file, written from a
benchmark's ``results.json`` by ``swarm-env pretrained --scores RESULTS``).

<cards table>

All are decentralised PPO policies with one set of parameters shared by every agent, acting on
the agent's own observation through a deepsets encoder of its neighbours (:mod:`agents.encoders`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent

#: name -> what it was trained on, and where its training record is (the module table).
CARDS: dict[str, dict[str, str]] = {
    "deepsets_2d_swarm": {"trained_on": "paper_2d_swarm, N = 25, 16 M agent-steps (the recommended 2D policy)",
                          "record": "docs/rl/ppo_deepsets_16M"},
    "deepsets_2d_faults_memory": {"trained_on": "paper_2d_swarm with the four faults drawn per episode, memory window",
                                  "record": "docs/rl/ppo_deepsets_faults_memory"},
    "deepsets_2d_paper_set": {"trained_on": "paper_2d_swarm on the paper's information set (observe='paper')",
                              "record": "docs/rl/ppo_deepsets_paper"},
    "deepsets_random_gyre_2d": {"trained_on": "random_gyre_2d: random blobs carried by the gyre, flow observed",
                                "record": "docs/beyond/rl/ppo_random_gyre_2d"},
    "deepsets_split_merge_2d": {"trained_on": "split_merge_2d: a boundary that splits and merges",
                                "record": "docs/beyond/rl/ppo_split_merge_2d"},
    "generalist_2d": {"trained_on": "generalist_2d_imitation trained on 12 M agent-steps by PPO anchored to it (agents.anchored: "
                                    "W = 3 times the squared distance of the mean action from the start's, after a 500,000-step "
                                    "critic warm-up), on the mixture generalist_2d_gyre_wide_spaced with w_collision 90; "
                                    "no law and no shield inside; swarm-env train --recipe generalist_2d",
                      "record": "docs/generalist/generalist_2d"},
    "generalist_2d_anchor10": {"trained_on": "generalist_2d_imitation trained on 12 M agent-steps by PPO anchored to it (agents.anchored: "
                                             "W = 10 times the squared distance of the mean action from the start's, after a 500,000-step "
                                             "critic warm-up), on the mixture generalist_2d_lag_heavy (the actuator lag 4 fault draws of 9) "
                                             "with w_collision 90; no law and no shield inside (shipped as generalist_2d until "
                                             "the looser anchor took the name, 2026-12-25); "
                                             "swarm-env train --recipe generalist_2d_anchor10",
                               "record": "docs/generalist/generalist_2d_anchor10"},
    "generalist_2d_imitation": {"trained_on": "generalist_2d_stage2, its encoder's link slots labelled (link_order), fitted to scripted "
                                              "teachers behind the separation shield (DAgger, 5 rounds on the mixture generalist_2d_long100: "
                                              "the snake at N <= 50 on the paper's and moving fields, its first 15 steps taught by "
                                              "generalist_2d_stage2 behind the shield but under lag, the gradient law elsewhere; the samples "
                                              "within 2 min_distance of a neighbour weighed 4 times); no law and no shield inside "
                                              "(shipped as generalist_2d until the anchored stage took the name, 2026-12-25); "
                                              "python -m agents.imitation --recipe generalist_2d_imitation",
                                "record": "docs/generalist/generalist_2d_imitation"},
    "generalist_2d_stage2": {"trained_on": "generalist_2d_stage1 trained on 4 M agent-steps more, with the gyres' wide "
                                           "error term at half the pull and w_collision 90 on the gyres (shipped as "
                                           "generalist_2d until the imitation stage took the name, 2026-12-24); no shield; "
                                           "swarm-env train --recipe generalist_2d_stage2",
                             "record": "docs/generalist/generalist_2d_stage2"},
    "generalist_2d_stage1": {"trained_on": "generalist_2d_base trained on 4 M agent-steps with the N = 100 paper worlds "
                                           "on 1000-step episodes and w_collision 30 (shipped as generalist_2d until "
                                           "2026-12-24); no shield; swarm-env train --recipe generalist_2d_stage1",
                             "record": "docs/generalist/generalist_2d_stage1"},
    "generalist_2d_base": {"trained_on": "every 2D world (mixture generalist_2d: the paper's field, moving fields, random "
                                         "fields, gyres, split-merge, the ellipse; N = 10-100; the four faults), from "
                                         "scratch, no shield; swarm-env train --recipe generalist_2d_base",
                           "record": "docs/generalist/generalist_2d_base"},
    "generalist_3d": {"trained_on": "generalist_3d_stage1 fitted to teachers (DAgger, 5 rounds on the mixture "
                                    "generalist_3d_curve): its own start on the spheres, the gradient law behind the "
                                    "separation shield on the curve; no law and no shield inside; "
                                    "python -m agents.imitation --recipe generalist_3d",
                      "record": "docs/generalist/generalist_3d"},
    "generalist_3d_stage1": {"trained_on": "generalist_3d_base trained on 3 M agent-steps with twice the pay for a tight "
                                           "hold (w_error 120, alive_bonus 1.0; shipped as generalist_3d until the "
                                           "imitation stage took the name, 2026-12-24); swarm-env train --recipe "
                                           "generalist_3d_stage1",
                             "record": "docs/generalist/generalist_3d_stage1"},
    "generalist_3d_base": {"trained_on": "the paper's 3D worlds (mixture generalist_3d: the sphere, moving and deforming "
                                         "spheres, the curve) in the local_padded frame, from scratch; "
                                         "swarm-env train --recipe generalist_3d_base",
                           "record": "docs/generalist/generalist_3d_base"},
}
PREFIX = "pretrained"

if __doc__:  # the module table is made from CARDS, the one list of them (python -OO strips docstrings)
    __doc__ = __doc__.replace("<cards table>", "\n".join(
        ["| name | trained on | training record (learning curve, evaluations) |", "| --- | --- | --- |"]
        + [f"| ``{name}`` | {card['trained_on']} | ``{card['record']}`` |" for name, card in CARDS.items()]
    ))


def names() -> list[str]:
    """The shipped policies' names."""
    return list(CARDS)


def directory(name: str) -> Path:
    """The package folder of the pretrained policy ``name``; ``ValueError`` naming the valid ones."""
    if name not in CARDS:
        raise ValueError(f"unknown pretrained policy {name!r}; expected one of: {', '.join(CARDS)}")
    path = ROOT / name
    if not (path / "policy.json").is_file():
        raise FileNotFoundError(f"pretrained policy {name!r} is not installed: no policy.json in {path}")
    return path


def scores() -> dict[str, Any]:
    """The benchmark scores of the shipped policies (``scores.json``), or {} if none were written."""
    path = ROOT / "scores.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def write_scores(results_path: str | Path) -> Path:
    """``scores.json`` from a benchmark's ``results.json``: per shipped policy, per suite, the IQM
    of its normalised score with its interval and the tasks it was counted on."""
    results = json.loads(Path(results_path).read_text())
    by_suite = results.get("aggregate_by_suite") or {results["suite"]: results["aggregate"]}
    out: dict[str, Any] = {"source": str(results_path), "git_commit": results.get("git_commit"),
                           "package_version": results.get("package_version"), "policies": {}}
    for name in CARDS:
        spec = f"{PREFIX}:{name}"
        entry = {suite: {"iqm": agg[spec]["iqm"], "tasks": len(agg[spec]["tasks"])} for suite, agg in by_suite.items() if spec in agg}
        if entry:
            out["policies"][name] = entry
    path = ROOT / "scores.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    return path


def table() -> str:
    """The ``swarm-env pretrained`` listing."""
    s = scores().get("policies", {})
    lines = ["| spec | trained on | benchmark (IQM of the normalised score, 95% interval) |", "| --- | --- | --- |"]
    for name, card in CARDS.items():
        bench = "; ".join(
            f"{suite}: {v['iqm']['estimate']:.2f} [{v['iqm']['low']:.2f}, {v['iqm']['high']:.2f}] on {v['tasks']} tasks"
            for suite, v in s.get(name, {}).items()
        ) or "not benchmarked"
        lines.append(f"| {PREFIX}:{name} | {card['trained_on']} | {bench} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``swarm-env pretrained`` (list), or ``swarm-env pretrained --scores RESULTS`` (write ``scores.json`` first)."""
    import argparse

    p = argparse.ArgumentParser(prog="swarm-env pretrained", description="The pretrained policies in the package.")
    p.add_argument("--scores", default=None, help="write scores.json from this benchmark results.json")
    args = p.parse_args(argv)
    if args.scores:
        if not Path(args.scores).is_file():
            p.error(f"argument --scores: no file {args.scores!r}")
        print(f"wrote {write_scores(args.scores)}")
    print(table())
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
