"""The learned-swarm tables of ``docs/rl/README.md`` from the evaluations ``docs/rl/evaluate.sh``
wrote: ``python -m agents.summary docs/rl`` (writes ``docs/rl/summary.md`` and prints it).

Every figure is read from a ``results.csv`` of ``swarm-env eval`` (32 held-out episodes, 8 for
``paper_2d_swarm_8/``; every agent, see :mod:`agents.metrics`) and set against the snake's row of
the same file, under the targets of issue 16:

| table | rows | the targets |
| --- | --- | --- |
| the 25-agent swarm | every policy of ``paper_2d_swarm/`` (and of ``paper_2d_swarm_8/``) | mean error at most the snake's, tracking error at most twice the snake's, at most 1 collision an episode, speed along at least half the snake's |
| swarm sizes | ``size_<N>/`` | mean error at most twice the snake's at that size, at most 1 collision an episode |
| faults | ``faults/<scenario>/`` | mean error below the snake's (on at least two of four scenarios), at most 1.5 times the policy's own on the clean swarm |
| information sets | ``paper_set/`` | as the 25-agent swarm, against the snake on the same set |
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path


def _rows(path: Path) -> dict[str, dict[str, float]]:
    with open(path) as fh:
        return {r["policy"]: {k: float(v) for k, v in r.items() if k != "policy"} for r in csv.DictReader(fh)}


def _pct(x: float) -> str:
    return f"{100 * x:.2f}%"


def _mark(ok: bool) -> str:
    return "yes" if ok else "**no**"


def _name(policy: str) -> str:
    return policy.replace("ppo:docs/rl/", "")


def swarm_table(rows: dict[str, dict[str, float]], title: str) -> list[str]:
    s = rows["snake"]
    out = [f"### {title}", "",
           "| policy | mean error | tracking error (x snake) | speed along | collisions / episode | closest pair | all four targets |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    for p, r in rows.items():
        ratio = r["tracking_error"] / s["tracking_error"]
        ok = (r["mean_error"] <= s["mean_error"] and ratio <= 2 and r["collisions"] <= 1
              and r["speed_along"] >= 0.5 * s["speed_along"])
        out.append(f"| {_name(p)} | {_pct(r['mean_error'])} | {_pct(r['tracking_error'])} ({ratio:.1f}) | "
                   f"{r['speed_along']:.2f} | {r['collisions']:.1f} | {r['min_pair_distance']:.3f} | "
                   f"{'(reference)' if p == 'snake' else _mark(ok)} |")
    return out + [""]


def size_table(root: Path) -> list[str]:
    out = ["### Swarm sizes (trained at N = 25, run unchanged)", "",
           "| N | policy | mean error (x snake) | tracking error | collisions / episode | within 2x the snake, at most 1 collision |",
           "| --- | --- | --- | --- | --- | --- |"]
    for path in sorted(root.glob("size_*/results.csv"), key=lambda p: int(p.parent.name.split("_")[1])):
        n = path.parent.name.split("_")[1]
        rows = _rows(path)
        s = rows["snake"]
        for p, r in rows.items():
            ratio = r["mean_error"] / s["mean_error"]
            ok = ratio <= 2 and r["collisions"] <= 1
            out.append(f"| {n} | {_name(p)} | {_pct(r['mean_error'])} ({ratio:.2f}) | {_pct(r['tracking_error'])} | "
                       f"{r['collisions']:.1f} | {'(reference)' if p == 'snake' else _mark(ok)} |")
    return out + [""]


def fault_table(root: Path, clean: dict[str, dict[str, float]]) -> list[str]:
    out = ["### Fault scenarios", "",
           "| scenario | policy | mean error | tracking error | collisions / episode | beats the snake | x own clean error |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    wins: dict[str, int] = {}
    for path in sorted(root.glob("faults/*/results.csv")):
        rows = _rows(path)
        s = rows["snake"]
        for p, r in rows.items():
            own = clean.get(p, {}).get("mean_error")
            beats = r["mean_error"] < s["mean_error"]
            if p != "snake":
                wins[p] = wins.get(p, 0) + beats
            ratio = f"{r['mean_error'] / own:.2f}" if own else "n/a"
            out.append(f"| {path.parent.name} | {_name(p)} | {_pct(r['mean_error'])} | {_pct(r['tracking_error'])} | "
                       f"{r['collisions']:.1f} | {'(reference)' if p == 'snake' else _mark(beats)} | {ratio} |")
    out += ["", "Scenarios (of the four) on which each policy's mean error is below the snake's: "
            + ", ".join(f"{_name(p)} {k}" for p, k in wins.items()), ""]
    return out


def summary(root: str | Path) -> str:
    """The tables (module docstring) as Markdown."""
    root = Path(root)
    clean = _rows(root / "paper_2d_swarm" / "results.csv")
    lines = ["# Learned swarms against the snake: the tables", "",
             f"Written by `python -m agents.summary {root}` from the `results.csv` files of `bash docs/rl/evaluate.sh`.", ""]
    lines += swarm_table(clean, "The 25-agent swarm (`paper_2d_swarm`, full information set)")
    if (root / "paper_2d_swarm_8" / "results.csv").is_file():
        lines += swarm_table(_rows(root / "paper_2d_swarm_8" / "results.csv"),
                             "The 25-agent swarm on the first release's protocol (8 episodes, the same seed)")
    lines += size_table(root)
    lines += fault_table(root, clean)
    if (root / "paper_set" / "results.csv").is_file():
        lines += swarm_table(_rows(root / "paper_set" / "results.csv"),
                             "The paper's information set (`observe=\"paper\"`), against the snake on the same set")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.summary", description=__doc__.splitlines()[0])
    p.add_argument("root", nargs="?", default="docs/rl")
    args = p.parse_args(argv)
    text = summary(args.root)
    (Path(args.root) / "summary.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
