"""What every scenario part is: a small typed, frozen object that validates itself and says what
it adds to the world.

A scenario (:class:`swarm_env.scenario.Scenario`) is composed of one part of each family:

| family | selector keyword | kinds (built in) | what a part of it adds |
| --- | --- | --- | --- |
| ``agents`` | | one | number, dimension, time step, speed limit, domain |
| ``field`` | ``field_kind`` | ``paper``, ``random``, ``carried``, ``splitting`` | the concentration ``C`` (its runtime field), what a reset draws |
| ``target`` | ``target`` | ``circle``, ``sphere``, ``curve``, ``level_set``, ``deforming_sphere``, ``ellipse`` | ``C0``, the true distance, observation blocks (``curve_*``), its outline in a drawing, a fused step if it has one |
| ``start`` | ``start`` | ``points``, ``ring``, ``sphere_grid``, ``curve``, ``random_ring``, ``blob`` | the start positions |
| ``topology`` | ``topology`` | ``none``, ``ring``, ``grid``, ``sensed`` | the links, their observation blocks, their lines in a drawing |
| ``sensing`` | | one | the ``k`` nearest agents within the sensing radius, and their blocks |
| ``faults`` | | one | sensor noise, failures, message loss (and its ``link_age`` block), actuator lag |
| ``reward`` | | one | the reward weights and shaping |

A part may need something of another slot's part: it declares it in ``needs`` (a tuple of
:class:`Need`), and the other kinds say what they have in ``provides``.
:meth:`swarm_env.scenario.Scenario.validate` checks every need before a world is built, so a
pairing that cannot work is a ``ValueError`` naming both parts and a fix, not a crash in a step.
The capabilities the built-in kinds provide:

| capability | provided by | what it is |
| --- | --- | --- |
| ``bumps`` | fields ``paper``, ``random``, ``splitting`` | the runtime field is a :class:`~swarm_env.fields.BumpField`: ``centres_at``, ``sigma``, ``weights`` (the float64 ``C - C0`` of ``observe_difference`` is summed bump by bump) |
| ``peak`` | fields ``paper``, ``random``, ``splitting``, ``carried`` | :meth:`~swarm_env.parts.field.FieldPart.peak`: where the concentration is highest at ``t = 0`` (the tallest bump, the first blob's centre), which ``random_ring`` starts around |
| ``blobs`` | field ``carried`` | released blobs (``blob_centres``), which the ``blob`` start places the agents in |

Every dataclass field of a part is also a flat keyword of ``make_config`` / ``parallel_env``
(``target_radius=3`` sets the target's), and the selector keyword swaps the part for another kind
(``target="level_set"``). A new kind is a subclass with a new ``kind``: defining the class
registers it, so a scenario with a new target shape is one new file (``docs/guides/adding.md``).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from swarm_env.checks import got, is_int, is_real
from swarm_env.parts.grid import check_grid_shape

#: The families in the order a scenario lists them (and validates them).
FAMILIES: dict[str, type[Part]] = {}
#: family -> kind -> part class.
KINDS: dict[str, dict[str, type[Part]]] = {}

_FLOAT_RULES: dict[str, str] = {
    "finite": "a finite number",
    "positive": "a positive finite number",
    "non-negative": "a finite number >= 0",
    "unbounded": "a positive number (inf: no limit)",
}


def param(default: Any, rule: str | None = None, **kwargs: Any) -> Any:
    """A part's field with its rule: ``"finite"``, ``"positive"``, ``"non-negative"``,
    ``"unbounded"`` (positive, ``inf`` allowed) for reals (ints accepted, bools and strings not),
    ``"int>=N"`` for ints (numpy ints too, not bools), ``"grid"`` for a periodic grid's shape
    (None or ``(ns, nr)``, with ``ns * nr == n_agents`` in a scenario); None: the part checks it
    itself."""
    return dataclasses.field(default=default, metadata={"rule": rule}, **kwargs)


def check_value(name: str, value: Any, rule: str) -> None:
    """``ValueError`` naming ``name`` and what it must be, unless ``value`` obeys ``rule``."""
    if rule == "grid":
        check_grid_shape(value)
        return
    if rule.startswith("int>="):
        low = int(rule[5:])
        if not (is_int(value) and value >= low):
            expected = "a positive int" if low == 1 else f"an int >= {low}"
            raise ValueError(f"{name} must be {expected}, got {got(value)}")
        return
    ok = is_real(value) and not math.isnan(value)
    if ok and rule != "unbounded":
        ok = math.isfinite(value)
    if ok and rule in ("positive", "unbounded"):
        ok = value > 0
    elif ok and rule == "non-negative":
        ok = value >= 0
    if not ok:
        raise ValueError(f"{name} must be {_FLOAT_RULES[rule]}, got {got(value)}")


@dataclasses.dataclass(frozen=True)
class Need:
    """What a part needs of the part in another slot: that its kind ``provides`` ``capability``.

    Attributes:
        slot: the slot of the part needed (``"field"``).
        capability: a name the needed part's kind lists in its ``provides`` (module table).
        what: the capability in words, for the error (``"a field of Gaussian bumps"``).
        when: None (always), or the name of a field of the needing part: the need holds only
            while that field is true (``observe_difference``).
    """

    slot: str
    capability: str
    what: str
    when: str | None = None


@dataclasses.dataclass(frozen=True)
class Part:
    """The base of every part. Subclasses are frozen dataclasses.

    Class attributes:
        family: the family (set once, on the family's base class).
        selector: the flat keyword that picks a kind of this family (None: one kind only).
        kind: the name of this kind; a subclass that sets it is registered under it.
        dims: the dimensions it lives in.
        needs: what it needs of the other slots' parts (:class:`Need`), checked by
            :meth:`swarm_env.scenario.Scenario.validate` before any world is built.
        provides: the capabilities it offers the others' needs (module table).
    """

    family: ClassVar[str] = ""
    selector: ClassVar[str | None] = None
    kind: ClassVar[str] = ""
    dims: ClassVar[tuple[int, ...]] = (2, 3)
    needs: ClassVar[tuple[Need, ...]] = ()
    provides: ClassVar[frozenset[str]] = frozenset()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "family" in cls.__dict__:
            FAMILIES[cls.family] = cls
            KINDS.setdefault(cls.family, {})
        if "kind" in cls.__dict__ and cls.kind:
            KINDS[cls.family][cls.kind] = cls

    # ------------------------------------------------------------------ parameters
    @classmethod
    def params(cls) -> tuple[str, ...]:
        """The flat keywords of this kind: its dataclass fields."""
        cached = cls.__dict__.get("_params")
        if cached is None:
            cached = tuple(f.name for f in dataclasses.fields(cls) if f.init)
            cls._params = cached  # per class (looked up in its own __dict__, not inherited)
        return cached

    def check_fields(self) -> None:
        """Each field on its own against its rule (type, NaN, infinity, range)."""
        for f in dataclasses.fields(self):
            rule = f.metadata.get("rule")
            if rule is not None:
                check_value(f.name, getattr(self, f.name), rule)

    def validate(self, scenario: Any) -> None:
        """Rules that involve the rest of the scenario (``ValueError`` naming the parameter).
        The base checks the dimension; subclasses add theirs and call it."""
        dim = scenario.agents.dim
        if dim not in self.dims:
            raise ValueError(self._dim_message(dim))
        for f in dataclasses.fields(self):
            if f.metadata.get("rule") == "grid":
                check_grid_shape(getattr(self, f.name), scenario.agents.n_agents, f"{self.selector} {self.kind!r}")

    def active_needs(self) -> tuple[Need, ...]:
        """The needs that hold for this part's field values (a need's ``when`` field true)."""
        return tuple(need for need in self.needs if need.when is None or bool(getattr(self, need.when)))

    def _dim_message(self, dim: int) -> str:
        lives = " or ".join(f"{d}D" for d in self.dims)
        return f"{self.selector or self.family} {self.kind!r} lives in {lives}, but dim={dim}"

    # ------------------------------------------------------------------ what it adds
    def obs_blocks(self, scenario: Any) -> list[tuple[str, int]]:
        """The observation blocks this part adds: ``(name, size)`` pairs."""
        return []

    def observe(self, world: Any) -> dict[str, np.ndarray]:
        """Values ``(E, N, size)`` of the blocks of :meth:`obs_blocks` that the compiled fill of
        :mod:`swarm_env.observations` does not know (a user's new block); zero for dead agents is
        applied by the world."""
        return {}

    def draw(self, ax: Any, world: Any, e: int, extent: float = 2.0) -> None:
        """Draw what this part shows of env ``e`` (the target's outline, the links) on ``ax``, whose
        2D view spans ``[-extent, extent]``."""

    def describe(self) -> str:
        """One line: kind and parameters."""
        values = ", ".join(f"{k}={getattr(self, k)!r}" for k in self.params())
        return f"{self.kind or self.family}({values})"
