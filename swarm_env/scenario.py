"""A scenario: one part of each family (:mod:`swarm_env.parts`), composed.

| attribute | family | default kind (the paper's 2D swarm, Section IV) |
| --- | --- | --- |
| ``agents`` | :class:`~swarm_env.parts.agents.Agents` | 25 agents in 2D, ``dt = 0.01``, ``v_max = 50`` |
| ``field`` | :mod:`swarm_env.parts.field` | ``paper`` |
| ``target`` | :mod:`swarm_env.targets` | ``circle`` of radius 2 |
| ``start`` | :mod:`swarm_env.parts.start` | ``ring`` of radius 0.4 |
| ``topology`` | :mod:`swarm_env.parts.topology` | ``ring`` |
| ``sensing`` | :class:`~swarm_env.parts.sensing.Proximity` | 4 nearest within 0.5 |
| ``faults`` | :class:`~swarm_env.parts.faults.Faults` | none |
| ``reward`` | :class:`~swarm_env.parts.reward.Reward` | ``w_error = 1``, ``w_progress = 0.05``, ``w_collision = 1`` |
| ``observation`` | :mod:`swarm_env.parts.observation` | ``full`` (``observe="paper"``: the paper's information set) |

Flat keywords. Every field of every part is a keyword of :meth:`Scenario.replace` (and so of
``make_config``, ``parallel_env``, ``vector_env``): ``n_agents=10`` goes to the agents,
``target_radius=3`` to the target. The selectors ``field_kind``, ``target``, ``start``,
``topology`` and ``observe`` swap a part for another kind, keeping the fields the two share
(``target="level_set", c0=0.1``). A keyword no kind has is a ``TypeError`` listing the valid
ones; a keyword of a kind the scenario does not use is a ``TypeError`` naming the kind it belongs to.
Reading works the same way: ``scenario.v_max``, ``scenario.field_kind``.

Composition. Any kind may be swapped in; :meth:`Scenario.validate` refuses a pairing that cannot
work before a world is built. Besides each part's own rules, a part declares what it needs of
another slot's part (``needs``, a :class:`~swarm_env.parts.base.Need`) and a kind says what it
offers (``provides``; the table of capabilities is in :mod:`swarm_env.parts.base`). An unmet need
is a ``ValueError`` naming both parts and the single swaps that would be accepted, e.g. ``start
'blob' needs a field of released blobs (carried); field_kind 'paper' has none: use start='ring' or
'random_ring'; or field_kind='carried'``. :func:`swarm_env.compat.accepted_kinds` tabulates, for
a scenario, which kind of each selector is accepted and why the others are not.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from swarm_env.observations import BLOCKS
from swarm_env.parts import (
    FAMILIES,
    KINDS,
    Agents,
    Faults,
    FieldPart,
    FullObservation,
    Need,
    ObservationSet,
    PaperField,
    Part,
    Proximity,
    Reward,
    RingLinks,
    RingStart,
    StartPart,
    TopologyPart,
)
from swarm_env.targets import CircleTarget, TargetPart

#: The part slots of a scenario, in the order they are validated; each is named after its part family.
SLOTS: tuple[str, ...] = (
    "agents", "sensing", "reward", "faults", "target", "topology", "field", "start", "observation",
)
#: Selector keyword -> slot.
SELECTORS: dict[str, str] = {
    "field_kind": "field", "target": "target", "start": "start", "topology": "topology", "observe": "observation",
}
#: Order of the observation blocks the compiled fill knows (:data:`swarm_env.observations.BLOCKS`);
#: other blocks follow, in part order.
BLOCK_ORDER: tuple[str, ...] = BLOCKS


def _label(part: Part) -> str:
    """A part as the user names it: ``target 'circle'`` (its selector and kind), or its family."""
    return f"{part.selector} {part.kind!r}" if part.selector else part.family


def flat_keywords() -> tuple[str, ...]:
    """Every flat keyword: ``name``, the selectors, and the fields of every registered kind."""
    names = ["name", *SELECTORS]
    for slot in SLOTS:
        for cls in [FAMILIES[slot], *KINDS[slot].values()]:
            names += [p for p in cls.params() if p not in names]
    return tuple(names)


@dataclasses.dataclass(eq=False)
class Scenario:
    """A world's whole configuration: a name and one part per slot (see the module table).

    Parts are frozen; :meth:`replace` returns a new scenario. Assigning a flat name
    (``scenario.w_error = 2``) swaps in a part with that value, so a world built on this scenario
    acts on it from its next step; the new value is validated with the rest of the scenario first
    (a bad one raises ``ValueError`` and changes nothing); ``changes`` counts such assignments.
    """

    name: str = "custom"
    agents: Agents = dataclasses.field(default_factory=Agents)
    field: FieldPart = dataclasses.field(default_factory=PaperField)
    target: TargetPart = dataclasses.field(default_factory=CircleTarget)
    start: StartPart = dataclasses.field(default_factory=RingStart)
    topology: TopologyPart = dataclasses.field(default_factory=RingLinks)
    sensing: Proximity = dataclasses.field(default_factory=Proximity)
    faults: Faults = dataclasses.field(default_factory=Faults)
    reward: Reward = dataclasses.field(default_factory=Reward)
    observation: ObservationSet = dataclasses.field(default_factory=FullObservation)

    # ------------------------------------------------------------------ flat view
    # The flat names are kept in the instance's __dict__ (refreshed whenever a part changes, which
    # only an assignment can do: parts are frozen), so that reading ``scenario.dt`` in a step is a
    # plain attribute lookup.
    def __getattr__(self, name: str) -> Any:
        # only called when normal lookup fails: not a flat name of any current part
        raise AttributeError(f"{type(self).__name__} {self.__dict__.get('name')!r} has no parameter {name!r}")

    def __setattr__(self, name: str, value: Any) -> None:
        if name in SLOTS or name == "name" or name.startswith("_"):
            object.__setattr__(self, name, value)
        else:
            # the parts that change are checked with the rest of the scenario before any is swapped
            # in: a bad value raises (ValueError naming it) and leaves the scenario as it was
            changed = {slot: dataclasses.replace(self.__dict__[slot], **{name: value}) for slot in self._slots_of(name)}
            Scenario(name=self.name, **{**self.parts(), **changed}).validate()
            for slot, part in changed.items():
                object.__setattr__(self, slot, part)
        if not name.startswith("_"):
            self._refresh_flat()
        object.__setattr__(self, "_changes", self.__dict__.get("_changes", 0) + 1)

    def _refresh_flat(self) -> None:
        """Write every current part's fields, and the selectors' kinds, into ``__dict__``."""
        d = self.__dict__
        for key in d.get("_flat_keys", ()):
            d.pop(key, None)
        flat: dict[str, Any] = {}
        for selector, slot in SELECTORS.items():
            if slot in d and selector not in SLOTS:
                flat[selector] = d[slot].kind
        for slot in SLOTS:
            part = d.get(slot)
            if part is not None:
                for p in part.params():
                    if p not in SLOTS and p != "name":
                        flat.setdefault(p, getattr(part, p))
        d.update(flat)
        d["_flat_keys"] = tuple(flat)

    @property
    def changes(self) -> int:
        """How many assignments this scenario has seen (its fields set at construction included)."""
        return self.__dict__.get("_changes", 0)

    def parts(self) -> dict[str, Part]:
        """Slot -> part, in :data:`SLOTS` order."""
        return {slot: getattr(self, slot) for slot in SLOTS}

    def _slots_of(self, name: str) -> list[str]:
        """The slots whose current part has the field ``name`` (``grid_shape`` may be two: the grid
        topology's and the grid start's); ``TypeError`` if none has it."""
        slots = [slot for slot in SLOTS if name in getattr(self, slot).params()]
        if slots:
            return slots
        for slot in SLOTS:
            owners = [kind for kind, cls in KINDS[slot].items() if name in cls.params()]
            if owners:
                selector = next(s for s, sl in SELECTORS.items() if sl == slot)
                raise TypeError(
                    f"{name!r} is a parameter of {selector} {' / '.join(map(repr, owners))}, but scenario "
                    f"{self.name!r} has {selector} {getattr(self, slot).kind!r}; pass {selector}={owners[0]!r} to use it"
                )
        raise TypeError(
            f"unknown keyword(s) {name!r} for scenario {self.name!r}; valid keywords: {', '.join(flat_keywords())}"
        )

    # ------------------------------------------------------------------ overrides
    def replace(self, **overrides: Any) -> Scenario:
        """A new scenario with the flat ``overrides`` applied (not validated: see :meth:`validate`)."""
        valid = flat_keywords()
        unknown = sorted(set(overrides) - set(valid))
        if unknown:
            raise TypeError(
                f"unknown keyword(s) {', '.join(map(repr, unknown))} for scenario {self.name!r}; "
                f"valid keywords: {', '.join(valid)}"
            )
        parts: dict[str, Any] = self.parts()
        name = overrides.pop("name", self.name)
        for selector, slot in SELECTORS.items():
            if selector in overrides:
                kind = overrides.pop(selector)
                kinds = KINDS[slot]
                if not (isinstance(kind, str) and kind in kinds):
                    raise ValueError(f"{selector} must be one of {tuple(kinds)}, got {kind!r}")
                old, cls = parts[slot], kinds[kind]
                if type(old) is not cls:
                    carried = {p: getattr(old, p) for p in cls.params() if p in old.params()}
                    parts[slot] = cls(**carried)
        new = Scenario(name=name, **parts)
        by_slot: dict[str, dict[str, Any]] = {}
        for key, value in overrides.items():
            for slot in new._slots_of(key):
                by_slot.setdefault(slot, {})[key] = value
        for slot, values in by_slot.items():
            object.__setattr__(new, slot, dataclasses.replace(getattr(new, slot), **values))
        new._refresh_flat()
        return new

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first inconsistent parameter and what it must be: each
        part's own fields first, then the rules that involve the rest of the scenario, then what
        each part needs of the others (:class:`swarm_env.parts.base.Need`: the error names both
        parts and the swaps that would be accepted). Nothing is built."""
        self._validate(suggest=True)

    def _validate(self, suggest: bool) -> None:
        for slot in SLOTS:
            part, family = getattr(self, slot), FAMILIES[slot]
            if not isinstance(part, family):
                raise ValueError(f"the {slot} of a scenario must be a {family.__module__}.{family.__name__}, got {part!r}")
            part.check_fields()
        for slot in SLOTS:
            getattr(self, slot).validate(self)
        for slot in SLOTS:
            for need in getattr(self, slot).active_needs():
                if need.capability not in getattr(self, need.slot).provides:
                    raise ValueError(self._unmet(slot, need, suggest))

    def _accepts(self, selector: str, kind: str) -> bool:
        """Whether the single swap ``selector=kind`` passes validation."""
        try:
            self.replace(**{selector: kind})._validate(suggest=False)
        except (ValueError, TypeError):
            return False
        return True

    def _unmet(self, slot: str, need: Need, suggest: bool) -> str:
        """The error of an unmet need of the part in ``slot``: both parts, the kinds that provide
        the capability and (``suggest``) the single swaps that would be accepted."""
        part, other, dim = getattr(self, slot), getattr(self, need.slot), self.agents.dim
        mine = _label(part) + (f" with {need.when}=True" if need.when is not None else "")
        providers = [k for k, cls in KINDS[need.slot].items() if need.capability in cls.provides and dim in cls.dims]
        where = f" ({', '.join(providers)})" if providers else ""
        message = f"{mine} needs {need.what}{where}; {_label(other)} has none"
        if not suggest:
            return message
        fixes = [f"{need.when}=False"] if need.when is not None else []
        for selector, kinds in ((part.selector, KINDS[slot]), (other.selector, providers)):
            if selector is not None:
                accepted = [k for k in kinds if self._accepts(selector, k)]
                if accepted:
                    fixes.append(f"{selector}=" + " or ".join(map(repr, accepted)))
        return message + (f": use {'; or '.join(fixes)}" if fixes else "")

    # ------------------------------------------------------------------ what the parts add
    def observation_layout(self) -> dict[str, slice]:
        """Name -> slice of the flat observation: the blocks of every part that the information
        set (``observe``) keeps, those the compiled fill knows in :data:`BLOCK_ORDER`, then the
        others in part order."""
        blocks = [("C", 1), ("grad_C", self.agents.dim)]
        for slot in SLOTS:
            blocks += getattr(self, slot).obs_blocks(self)
        blocks = [b for b in blocks if self.observation.keeps(b[0])]
        rank = {name: i for i, name in enumerate(BLOCK_ORDER)}
        blocks.sort(key=lambda b: rank.get(b[0], len(rank)))  # stable: new blocks keep part order
        layout, start = {}, 0
        for block, size in blocks:
            if block in layout:
                raise ValueError(f"two parts of scenario {self.name!r} add the observation block {block!r}")
            layout[block] = slice(start, start + size)
            start += size
        return layout

    def flat(self) -> dict[str, Any]:
        """The scenario as flat keywords: ``name``, the selectors' kinds and every part's fields,
        so that ``make_config(s.name, **s.flat())`` rebuilds it (what run directories record)."""
        out: dict[str, Any] = {"name": self.name}
        out.update({selector: getattr(self, slot).kind for selector, slot in SELECTORS.items()})
        for part in self.parts().values():
            out.update({p: getattr(part, p) for p in part.params()})
        return out

    def describe(self) -> str:
        """One line per part."""
        return "\n".join(f"{slot}: {part.describe()}" for slot, part in self.parts().items())
