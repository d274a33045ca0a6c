"""Which parts compose: for a scenario, every kind each selector accepts, and why a refused one is
refused.

| function | returns |
| --- | --- |
| :func:`accepted_kinds` | selector -> kind -> None (the single swap is accepted) or the refusal message |

A swap is accepted when :meth:`swarm_env.scenario.Scenario.validate` passes on the swapped
scenario: the parts' own rules, those between parts, and the needs each part declares of the
others (:class:`swarm_env.parts.base.Need`; a refused need names both parts and the swaps that
would be accepted). Nothing is built: no world, no field. The documentation's
scenario pages show this table.
"""

from __future__ import annotations

from swarm_env.parts import KINDS
from swarm_env.scenario import SELECTORS, Scenario
from swarm_env.scenarios import make_config


def accepted_kinds(scenario: str | Scenario) -> dict[str, dict[str, str | None]]:
    """Selector -> kind -> None if ``make_config(scenario, **{selector: kind})`` is accepted, else
    the message of the ``ValueError`` or ``TypeError`` that refuses it.

    Args:
        scenario: a registered scenario's name (:func:`swarm_env.list_scenarios`) or a
            :class:`~swarm_env.scenario.Scenario` (left unchanged).

    Returns:
        One entry per selector (:data:`swarm_env.scenario.SELECTORS`: ``field_kind``, ``target``,
        ``start``, ``topology``, ``observe``), each with one entry per registered kind of its slot
        (:data:`swarm_env.parts.KINDS`), so a new kind appears with no edit here. The scenario's
        own kind is always accepted.

    Raises:
        ValueError: ``scenario`` is not a registered name (the message lists them).
        TypeError: ``scenario`` is neither a name nor a ``Scenario``.
    """
    if not isinstance(scenario, (str, Scenario)):
        raise TypeError(f"accepted_kinds needs a scenario name or a Scenario, got {scenario!r}")
    base = make_config(scenario)  # an unknown name is a ValueError listing the valid ones
    table: dict[str, dict[str, str | None]] = {}
    for selector, slot in SELECTORS.items():
        row: dict[str, str | None] = {}
        for kind in KINDS[slot]:
            try:
                make_config(base, **{selector: kind})
            except (ValueError, TypeError) as exc:
                row[kind] = str(exc)
            else:
                row[kind] = None
        table[selector] = row
    return table
