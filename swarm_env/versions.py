"""Versions: of the env ids, and of each scenario, with what changed.

As in Gymnasium and PettingZoo, a change that alters trajectories (observations, dynamics,
rewards or episode ends, for the same seed and actions) bumps the version, and results name the
version they were measured on. Two levels are kept:

| what | where | current |
| --- | --- | --- |
| the env ids ``swarm_env/Boundary-vN`` (PettingZoo) and ``swarm_env/BoundaryCentral-vN`` (Gymnasium) | :data:`ENV_ID`, :data:`CENTRAL_ENV_ID` | v3 |
| each scenario, ``<name>-vN`` in benchmark results | :func:`scenario_version`, :func:`version_history` | v0, or the last entry of :data:`HISTORY` |

The env id's version is bumped whenever any scenario's is; a retired id (``swarm_env/Boundary-v0``, ``-v1``, ``-v2``)
stays registered, and making it raises :class:`RetiredVersionError` naming what changed and the
id to use instead (Gymnasium raises ``DeprecatedEnv`` for the same case).

A scenario registered outside this package starts at v0 with the history "first release"; its
author adds entries to :data:`HISTORY` (``HISTORY["my_scenario"] = ((0, "..."), (1, "..."))``).
"""

from __future__ import annotations

ENV_VERSION = 3
ENV_ID = f"swarm_env/Boundary-v{ENV_VERSION}"
CENTRAL_ENV_ID = f"swarm_env/BoundaryCentral-v{ENV_VERSION}"

_FIRST = (0, "first release (swarm_env 0.1.0)")

#: Scenario -> ((version, what changed), ...), oldest first. Scenarios not named here are at v0.
HISTORY: dict[str, tuple[tuple[int, str], ...]] = {
    "paper_3d_curve": (
        _FIRST,
        (
            1,
            "swarm_env 0.2.0: observe='paper' keeps curve_offset and curve_tangent on curve targets (the paper's "
            "agents are given the prescribed curve: Sec. V evaluates C0 on eq. (exquisite), Sec. I says 'each "
            "agent has the position of the boundary'; PAPER_NOTES item 14); grad_C0 is still withheld. "
            "observe='full' is unchanged.",
        ),
    ),
    "ellipse_2d": (
        _FIRST,
        (
            1,
            "swarm_env 0.2.0: the nearest point of the ellipse by bisection. Four Newton steps from the scaled "
            "angle ended on a farther point from some starts inside the ellipse, which overstated the relative "
            "error (by up to 1.75 at the ring start) and gave grad C0 up to 1e12; C0, grad C0, the relative "
            "error, the reward and the tangent change wherever that happened.",
        ),
    ),
    "gyre_2d": (
        _FIRST,
        (
            1,
            "swarm_env 0.2.0: the level set's nearest point for a point the Newton steps leave lost (a last step "
            "cut to max_step or above 1e-4, or a flat field off the blob, where version 0 reported a distance of "
            "0): a point of the level set found along the Newton ray or towards the nearest puff centres inside "
            "it. The distance, the relative error, the reward and the tangent change wherever that happens.",
        ),
    ),
    "random_gyre_2d": (
        _FIRST,
        (1, "swarm_env 0.2.0: as gyre_2d-v1 (the level set's nearest point for the points the Newton steps leave lost)."),
    ),
}

#: Env id versions: (version, what changed).
ENV_HISTORY: tuple[tuple[int, str], ...] = (
    (0, "first release (swarm_env 0.1.0)"),
    (1, "swarm_env 0.2.0: paper_3d_curve-v1 (observe='paper' keeps the curve blocks); every other scenario unchanged"),
    (2, "swarm_env 0.2.0: ellipse_2d-v1 (the exact nearest point of the ellipse); every other scenario unchanged"),
    (3, "swarm_env 0.2.0: gyre_2d-v1 and random_gyre_2d-v1 (the level set's distance off the blob, where v0 "
        "reported 0); every other scenario unchanged"),
)


class RetiredVersionError(ValueError):
    """An env id or scenario version that no longer exists was asked for."""


def version_history(name: str) -> list[tuple[int, str]]:
    """The versions of scenario ``name``, oldest first: ``[(version, what changed), ...]``."""
    return list(HISTORY.get(name, (_FIRST,)))


def scenario_version(name: str) -> int:
    """The current version of scenario ``name`` (0 unless :data:`HISTORY` says otherwise)."""
    return version_history(name)[-1][0]


def versioned_name(name: str) -> str:
    """``<name>-v<version>``: how results name the scenario they were measured on."""
    return f"{name}-v{scenario_version(name)}"


def _retired(old_id: str, new_id: str):
    def make(*_args, **_kwargs):
        changes = "; ".join(f"v{v}: {what}" for v, what in ENV_HISTORY if v > int(old_id.rsplit("-v", 1)[1]))
        raise RetiredVersionError(f"{old_id} is retired ({changes}); use {new_id}")

    make.__doc__ = (
        f"The entry point of the retired id ``{old_id}``: makes no env, raises :class:`RetiredVersionError` "
        f"naming what changed since and the id to use, ``{new_id}``."
    )
    return make


#: Entry points of the retired ids (registered by ``import swarm_env``).
retired_boundary_v0 = _retired("swarm_env/Boundary-v0", ENV_ID)
retired_central_v0 = _retired("swarm_env/BoundaryCentral-v0", CENTRAL_ENV_ID)
retired_boundary_v1 = _retired("swarm_env/Boundary-v1", ENV_ID)
retired_central_v1 = _retired("swarm_env/BoundaryCentral-v1", CENTRAL_ENV_ID)
retired_boundary_v2 = _retired("swarm_env/Boundary-v2", ENV_ID)
retired_central_v2 = _retired("swarm_env/BoundaryCentral-v2", CENTRAL_ENV_ID)
