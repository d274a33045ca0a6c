"""The observation and action frames of the learning adapters (``frame=`` of
:class:`swarm_env.vector.BoundaryVecEnv`, the RLlib, TorchRL and BenchMARL envs and
:class:`agents.policies.LearnedPolicy`); their layout tables are in :mod:`swarm_env.vector`.

Plain numpy (no learning framework imported), so every backend shares the one encoding.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from swarm_env.checks import got, is_real
from swarm_env.kernels import clip_scale

#: The speed of an action component of 1 (``action_scale``) unless a run says otherwise.
DEFAULT_ACTION_SCALE = 5.0
FRAMES = ("world", "gradient", "gradient_log", "world_padded", "local_padded")
#: The frames whose layout is the 3D union :data:`PADDED_3D` (one policy for the surface and the curve).
PADDED_FRAMES = ("world_padded", "local_padded")
#: The frames in the agent's own ``(n, t)`` axes (2D only; actions decoded in the same axes).
LOCAL_FRAMES = ("gradient", "gradient_log")
#: ``distance_log = sign(d) log(1 + abs(d) / DISTANCE_LOG_SCALE)`` of the ``gradient_log`` frame.
DISTANCE_LOG_SCALE = 1e-3
_DISTANCE_CLIP = 2.0
#: The layout of ``frame="world_padded"``: the union of the 3D scenarios' world layouts (the
#: sphere grid's 12 links, the curve's blocks), each block at a fixed place; a world fills the
#: blocks it has and leaves the rest zero (masks 0), so one policy reads the surface and the curve.
PADDED_3D: tuple[tuple[str, int], ...] = (
    ("C", 1), ("grad_C", 3), ("C0", 1), ("grad_C0", 3), ("curve_offset", 3), ("curve_tangent", 3),
    ("link_rel", 36), ("link_C", 12), ("link_mask", 12), ("proximity_rel", 12), ("proximity_mask", 4),
)


#: ``frame="local_padded"``: :data:`PADDED_3D` in the agent's own axes ``(n, t1, t2)``, with the
#: scalar blocks of ``gradient_log`` and the links' ``C`` relative to the agent's.
LOCAL_PADDED_3D: tuple[tuple[str, int], ...] = (
    ("C", 1), ("C_minus_C0", 1), ("grad_norm", 1), ("distance_estimate", 1), ("distance_log", 1),
    ("grad_C", 3), ("grad_C0", 3), ("curve_offset", 3), ("curve_tangent", 3),
    ("link_rel", 36), ("link_dC", 12), ("link_mask", 12), ("proximity_rel", 12), ("proximity_mask", 4),
)
_LOCAL_VECTORS_3D = ("grad_C", "grad_C0", "curve_offset", "curve_tangent", "link_rel", "proximity_rel")


def _fixed_layout(blocks: Sequence[tuple[str, int]]) -> dict[str, slice]:
    """Consecutive slices of the ``(name, size)`` blocks, in order."""
    layout, start = {}, 0
    for name, n in blocks:
        layout[name] = slice(start, start + n)
        start += n
    return layout


def local_basis_3d(g: np.ndarray) -> np.ndarray:
    """The agent's axes ``(..., 3, 3)``, rows ``n, t1, t2``: ``n = g / abs(g)`` (the x axis where
    ``g`` vanishes), ``t1`` the unit ``e x n`` with ``e`` the z axis (the x axis where ``n`` is
    within 26 degrees of z, so the cross product never vanishes), ``t2 = n x t1``. A 3D sphere has
    no tangent field without a singular point, so ``t1`` and ``t2`` turn abruptly where ``e``
    switches; ``n``, the axis that matters for reaching a surface, is smooth."""
    norm = np.linalg.norm(g, axis=-1, keepdims=True)
    ok = norm > 1e-9
    n = np.where(ok, g / np.where(ok, norm, 1.0), np.array([1.0, 0.0, 0.0]))
    e = np.where(np.abs(n[..., 2:3]) > 0.9, np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]))
    t1 = np.cross(e, n)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return np.stack([n, t1, np.cross(n, t1)], axis=-2)


def _write_scalars(out: np.ndarray, layout: dict[str, slice], c: np.ndarray, diff: np.ndarray, gnorm: np.ndarray) -> None:
    """The scalar blocks of the local frames into ``out``: ``C``, ``C_minus_C0``, ``grad_norm``,
    the Newton estimate ``distance_estimate = (C - C0) / abs(grad(C - C0))`` clipped to
    ``[-2, 2]``, and (where the layout has it) ``distance_log``."""
    distance = np.clip(diff / np.maximum(gnorm, 1e-6), -_DISTANCE_CLIP, _DISTANCE_CLIP)
    out[..., layout["C"].start] = c
    out[..., layout["C_minus_C0"].start] = diff
    out[..., layout["grad_norm"].start] = gnorm
    out[..., layout["distance_estimate"].start] = distance
    if "distance_log" in layout:
        out[..., layout["distance_log"].start] = np.sign(distance) * np.log1p(np.abs(distance) / DISTANCE_LOG_SCALE)


def _local_padded(obs: np.ndarray, world_layout: dict[str, slice], alive: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """``frame="local_padded"``: the padded observation turned into the agent's axes, and those axes."""
    padded, _ = encode_observation(obs, world_layout, "world_padded")
    pl, layout = _padded_layout(world_layout), _fixed_layout(LOCAL_PADDED_3D)
    g = padded[..., pl["grad_C"]] - padded[..., pl["grad_C0"]]  # zero grad_C0 on the paper's set: grad C
    basis = local_basis_3d(g.astype(np.float64))
    out = np.zeros(obs.shape[:-1] + (layout["proximity_mask"].stop,), dtype=np.float32)
    c = padded[..., pl["C"].start]
    _write_scalars(out, layout, c, c - padded[..., pl["C0"].start], np.linalg.norm(g, axis=-1))
    for name in _LOCAL_VECTORS_3D:
        v = padded[..., pl[name]].reshape(obs.shape[:-1] + (-1, 3))
        out[..., layout[name]] = np.einsum("...mj,...ij->...mi", v, basis).reshape(obs.shape[:-1] + (-1,))
    mask = padded[..., pl["link_mask"]]
    out[..., layout["link_dC"]] = (padded[..., pl["link_C"]] - c[..., None]) * mask
    out[..., layout["link_mask"]] = mask
    out[..., layout["proximity_mask"]] = padded[..., pl["proximity_mask"]]
    if alive is None:
        alive = np.any(obs != 0, axis=-1)
    out *= alive[..., None]
    return out, basis


def _padded_layout(world_layout: dict[str, slice]) -> dict[str, slice]:
    """The ``world_padded`` layout, or ``ValueError`` naming the block that does not fit it."""
    sizes = dict(PADDED_3D)
    if world_layout["grad_C"].stop - world_layout["grad_C"].start != 3:
        raise ValueError("frame 'world_padded' is the 3D scenarios' union layout: it needs a 3D world")
    for name, s in world_layout.items():
        if name not in sizes or s.stop - s.start > sizes[name]:
            raise ValueError(f"frame 'world_padded' has no room for block {name!r} of size {s.stop - s.start}; "
                             f"its blocks are {dict(PADDED_3D)}")
    return _fixed_layout(PADDED_3D)


def frame_layout(world_layout: dict[str, slice], frame: str) -> dict[str, slice]:
    """The observation layout of ``frame`` (name -> slice), given the world's layout."""
    if frame == "world":
        return dict(world_layout)
    if frame == "world_padded":
        return _padded_layout(world_layout)
    if frame == "local_padded":
        _padded_layout(world_layout)  # the same check
        return _fixed_layout(LOCAL_PADDED_3D)
    if frame not in LOCAL_FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
    size = {name: s.stop - s.start for name, s in world_layout.items()}
    sizes = [("C", 1), ("C_minus_C0", 1), ("grad_norm", 1), ("distance_estimate", 1)]
    if frame == "gradient_log":
        sizes.append(("distance_log", 1))
    sizes.append(("grad_C", 2))
    if "grad_C0" in size:  # not on the paper's information set (observe="paper")
        sizes.append(("grad_C0", 2))
    if "flow_velocity" in size:  # a carried field with observe_flow=True
        sizes.append(("flow_velocity", 2))
    if "link_rel" in size:
        sizes += [("link_rel", size["link_rel"]), ("link_dC", size["link_C"]), ("link_mask", size["link_mask"])]
    if "proximity_rel" in size:
        sizes += [("proximity_rel", size["proximity_rel"]), ("proximity_mask", size["proximity_mask"])]
    return _fixed_layout(sizes)


def gradient_frame(obs: np.ndarray, world_layout: dict[str, slice]) -> np.ndarray:
    """The unit normal ``n = grad(C - C0) / abs(grad(C - C0))`` of each agent, ``(..., 2)``
    (the x axis where the gradient vanishes; ``grad C`` alone on the paper's information set)."""
    g = obs[..., world_layout["grad_C"]]
    if "grad_C0" in world_layout:
        g = g - obs[..., world_layout["grad_C0"]]
    return np.stack(_unit_normal(g[..., 0], g[..., 1])[:2], axis=-1)


def _unit_normal(g0: np.ndarray, g1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Components of ``g / abs(g)`` (``(1, 0)`` where ``g`` vanishes) and ``abs(g)``."""
    norm = np.sqrt(g0 * g0 + g1 * g1)
    ok = norm > 1e-9
    inv = np.where(ok, 1.0 / np.where(ok, norm, 1.0), 0.0)
    return np.where(ok, g0 * inv, 1.0), g1 * inv, norm


_VECTOR_GROUPS = ("grad_C", "grad_C0", "flow_velocity", "link_rel", "proximity_rel")


@functools.lru_cache(maxsize=32)
def _plan(world_key: tuple[tuple[str, int, int], ...], frame: str) -> tuple[dict[str, slice], np.ndarray, np.ndarray]:
    """The local frame's layout and the (x, y) column pairs of every 2D vector, source and
    destination, for a world layout given as ``((name, start, stop), ...)``."""
    wl = {name: slice(a, b) for name, a, b in world_key}
    layout = frame_layout(wl, frame)
    groups = [name for name in _VECTOR_GROUPS if name in wl]
    src = np.concatenate([np.arange(wl[n].start, wl[n].stop) for n in groups]).reshape(-1, 2)
    dst = np.concatenate([np.arange(layout[n].start, layout[n].stop) for n in groups]).reshape(-1, 2)
    return layout, src, dst


def encode_observation(
    obs: np.ndarray, world_layout: dict[str, slice], frame: str, alive: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray | None]:
    """The observation in ``frame`` and the normal used (None in the world frame).

    ``obs`` is the world's observation ``(..., D)``; the result is float32 ``(..., D')`` laid out
    as :func:`frame_layout` says. Dead agents (``alive`` False, or an all-zero observation when
    ``alive`` is not given) stay all zero.
    """
    if frame == "world":
        return obs, None
    if frame == "world_padded":  # world axes, each block copied to its fixed place
        layout = _padded_layout(world_layout)
        out = np.zeros(obs.shape[:-1] + (layout["proximity_mask"].stop,), dtype=np.float32)
        for name, s in world_layout.items():
            out[..., layout[name].start:layout[name].start + s.stop - s.start] = obs[..., s]
        return out, None
    if frame == "local_padded":
        return _local_padded(obs, world_layout, alive)
    if frame not in LOCAL_FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
    wl = world_layout
    layout, src, dst = _plan(tuple((k, s.start, s.stop) for k, s in wl.items()), frame)
    gc = wl["grad_C"].start
    g0, g1 = obs[..., gc], obs[..., gc + 1]
    if "grad_C0" in wl:
        gc0 = wl["grad_C0"].start
        g0, g1 = g0 - obs[..., gc0], g1 - obs[..., gc0 + 1]
    n0, n1, gnorm = _unit_normal(g0, g1)
    out = np.zeros(obs.shape[:-1] + (max(s.stop for s in layout.values()),), dtype=np.float32)
    c = obs[..., wl["C"].start]
    _write_scalars(out, layout, c, c - obs[..., wl["C0"].start], gnorm)
    # every 2D vector of the observation, rotated into (n, t) in one pass
    vx, vy = obs[..., src[:, 0]], obs[..., src[:, 1]]
    a0, a1 = n0[..., None], n1[..., None]
    out[..., dst[:, 0]] = vx * a0 + vy * a1
    out[..., dst[:, 1]] = vy * a0 - vx * a1
    if "link_rel" in layout:
        mask = obs[..., wl["link_mask"]]
        out[..., layout["link_dC"]] = (obs[..., wl["link_C"]] - c[..., None]) * mask
        out[..., layout["link_mask"]] = mask
    if "proximity_rel" in layout:
        out[..., layout["proximity_mask"]] = obs[..., wl["proximity_mask"]]
    # a dead agent's observation is all zero: keep it all zero here too
    if alive is None:
        alive = np.any(obs != 0, axis=-1)
    out *= alive[..., None]
    return out, np.stack([n0, n1], axis=-1)


def check_action_power(power: object) -> float:
    """``action_power`` as a float, or ``ValueError`` naming it: a real number of at least 1."""
    if not (is_real(power) and np.isfinite(power) and power >= 1):
        raise ValueError(f"action_power must be a real number of at least 1 (1: linear), got {got(power)}")
    return float(power)


def decode_action(actions: np.ndarray, normal: np.ndarray | None, action_scale: float,
                  action_power: float = 1.0) -> np.ndarray:
    """World-frame velocities ``(..., dim)`` from normalised actions in ``[-1, 1]``.

    Each component ``a_i`` (clipped to ``[-1, 1]``) becomes ``action_scale * sign(a_i) *
    abs(a_i) ** action_power``. With ``action_power`` 1 (the default) this is linear. Above 1 a
    small action means a much smaller speed, while the bound stays ``action_scale``. A Gaussian
    policy's noise then moves an agent that holds still (``a`` near 0) far less than one that
    travels fast (the noise is about ``action_scale * sigma ** action_power`` at ``a = 0``).

    ``normal`` is the frame of :func:`encode_observation`: None in the world frames, the normal
    ``(..., 2)`` in 2D, the axes ``(..., 3, 3)`` of ``local_padded`` (``v = a_0 n + a_1 t1 + a_2 t2``).
    """
    if action_power == 1.0:
        a = clip_scale(actions, action_scale)  # to the action space [-1, 1], in one compiled pass
    else:
        a = clip_scale(actions, 1.0)
        a = action_scale * np.sign(a) * np.abs(a) ** action_power
    if normal is None:
        return a
    if normal.ndim == a.ndim + 1:
        return np.einsum("...i,...ij->...j", a, normal)
    n = normal
    return np.stack(
        [a[..., 0] * n[..., 0] - a[..., 1] * n[..., 1], a[..., 0] * n[..., 1] + a[..., 1] * n[..., 0]], axis=-1
    )


def encode_velocity(velocity: np.ndarray, normal: np.ndarray | None, action_scale: float,
                    action_power: float = 1.0) -> np.ndarray:
    """The actions in ``[-1, 1]`` that :func:`decode_action` turns into ``velocity`` (world frame,
    ``(..., dim)``): the inverse of the decoding, for a teacher's commands (:mod:`agents.imitation`).

    The velocity is written in the frame's axes (``normal`` as :func:`decode_action` takes it),
    divided by ``action_scale`` and each component uncurved, ``sign(u) abs(u) ** (1 / action_power)``.
    A component beyond the bound (a speed above ``action_scale`` along that axis) is clipped to
    ``[-1, 1]``: the nearest action there is, whose decoding is then slower than ``velocity``.
    """
    v = np.asarray(velocity, dtype=np.float64)
    if normal is None:
        u = v
    elif normal.ndim == v.ndim + 1:  # 3D axes (..., 3, 3), rows n, t1, t2
        u = np.einsum("...j,...ij->...i", v, normal)
    else:  # 2D: n and t = (-n_y, n_x)
        n = normal
        u = np.stack([v[..., 0] * n[..., 0] + v[..., 1] * n[..., 1], v[..., 1] * n[..., 0] - v[..., 0] * n[..., 1]], axis=-1)
    u = np.clip(u / action_scale, -1.0, 1.0)
    if action_power != 1.0:
        u = np.sign(u) * np.abs(u) ** (1.0 / action_power)
    return u.astype(np.float32)


#: The scalar blocks a local frame's ``history`` remembers (those of the frame that are present).
HISTORY_BLOCKS = ("C_minus_C0", "distance_estimate", "distance_log")


class ScalarHistory:
    """The block ``history``: the values of :data:`HISTORY_BLOCKS` at each of the ``steps``
    previous observations, oldest first, ``(..., steps * h)``; a memory that lets a feedforward
    policy average sensor noise over time. At the start of an episode (``restart``) the past is
    the present repeated. :class:`swarm_env.vector.BoundaryVecEnv` (``history=``) and
    :class:`agents.policies.LearnedPolicy` keep one each, updated by the same calls."""

    def __init__(self, layout: dict[str, slice], steps: int) -> None:
        if not (isinstance(steps, int) and steps >= 1):
            raise ValueError(f"history must be a positive int (steps remembered), got {steps!r}")
        self.columns = [layout[b].start for b in HISTORY_BLOCKS if b in layout]
        self.steps = steps
        self.size = steps * len(self.columns)
        self._past: np.ndarray | None = None  # (..., steps, h)
        self._last: np.ndarray | None = None  # (..., h)

    def block(self, features: np.ndarray, alive: np.ndarray, restart: np.ndarray | None = None,
              push: bool = True) -> np.ndarray:
        """The block for ``features`` ``(E, N, D)`` (the frame's observation now), zero for the
        agents not ``alive`` ``(E, N)``. ``push``: a step was taken since the last call;
        ``restart`` ``(E,)`` marks envs whose episode starts now (all of them on the first call)."""
        now = features[..., self.columns]
        if self._past is None:
            restart = np.ones(features.shape[0], dtype=bool)
            self._past = np.repeat(now[..., None, :], self.steps, axis=-2)
            self._last = now.copy()
        elif push:
            self._past = np.concatenate([self._past[..., 1:, :], self._last[..., None, :]], axis=-2)
            self._last = now.copy()
        if restart is not None and restart.any():
            self._past[restart] = now[restart][..., None, :]
            self._last[restart] = now[restart]
        return (self._past.reshape(features.shape[:-1] + (self.size,)) * alive[..., None]).astype(np.float32)

    def reset(self) -> None:
        self._past = self._last = None
