"""A concentration carried by a flow, as Gaussian puffs (a Lagrangian puff model).

The transport. The released concentration is a sum of small Gaussian puffs,
``F(x, t) = sum_m w_m exp(-(x - c_m)^T S_m^-1 (x - c_m))``, ``C = tanh(F - offset)`` as in the
paper's field (eq. (confunction) is the case ``S_m = sigma^2 I`` at rest). Each puff's centre is
advected, ``dc/dt = u(c, t)``, and its shape sheared by the velocity gradient ``J = grad u`` at
the centre, ``dS/dt = J S + S J^T + 4 K I`` (``K`` a diffusivity), with the height scaled by
``sqrt(det S0 / det S)`` so that each puff's mass is kept. Centres and shapes are integrated with
RK4 on substeps of at most ``max_step``.

Why puffs, not a grid solver: the field stays analytic (``grad C`` exact at any point, no
numerical diffusion, no grid to resolve), its cost is ``O(puffs x points)`` with no state beyond
the puffs, and a blob made of many small puffs stretches and folds with the flow. Its limits:
each puff is deformed linearly (exact while it is small against the flow's length scale; a puff
stretched much longer than that does not bend with it), and puffs never split, so after several
periods the folds of a thin filament are resolved only as finely as the puffs are spaced. In an
incompressible flow ``det S`` is constant, so without diffusion the heights never change.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from swarm_env.flows import Flow
from swarm_env.kernels.carried import NOT_KNOWN, advance_puffs, puff_field, puff_level_set


@dataclass
class PuffField:
    """A batched puff field: ``centres0`` ``(E, M, 2)``, ``shapes0`` ``(E, M, 2, 2)`` and
    ``weights0`` ``(E, M)`` at ``t = 0`` (zero weights are padding), carried by ``flow``.

    The state is integrated forward on demand: :meth:`evaluate` at times later than the stored
    state's advances it; an earlier time (a render of the past) integrates again from ``t = 0``.
    A flow with a compiled form (``flow.compiled()``, :mod:`swarm_env.kernels.carried`) advances
    in one compiled pass; any other in numpy (:meth:`advance_numpy`). With ``shared`` (every env
    released the same puffs, as a scenario's fixed blobs) the state is a function of time alone,
    so envs whose clocks agree are advanced once (in lockstep: one env's work, not ``E``).
    """

    centres0: np.ndarray
    shapes0: np.ndarray
    weights0: np.ndarray
    flow: Flow
    offset: float = 0.75
    diffusivity: float = 0.0
    max_step: float = 0.01
    #: ``(E, 2)``: where each env released its first blob (a blob start places the agents there).
    blob_centres: np.ndarray | None = None
    #: every env holds the same puffs at ``t = 0`` (its state is then a function of time alone)
    shared: bool = False
    _state: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        compiled = getattr(self.flow, "compiled", None)
        self._compiled = compiled() if callable(compiled) else None
        if self._compiled is not None:
            rates, params = self._compiled
            if not hasattr(rates, "py_func"):
                raise TypeError(f"a flow's compiled rates must be a numba function (numba.njit), got {rates!r}")
            self._compiled = (rates, np.ascontiguousarray(params, dtype=np.float64))
        if self.shared and not ((self.centres0 == self.centres0[:1]).all() and (self.weights0 == self.weights0[:1]).all()
                                and (self.shapes0 == self.shapes0[:1]).all()):
            raise ValueError("shared=True needs the same puffs in every env at t = 0 (centres0, shapes0, weights0)")
        self.restart(np.arange(self.centres0.shape[0]))

    @property
    def dim(self) -> int:
        return 2

    def restart(self, envs: np.ndarray) -> None:
        """Set the puffs of ``envs`` back to their state at ``t = 0``."""
        if not self._state:
            self._state = {"t": np.zeros(self.centres0.shape[0]), "c": self.centres0.copy(), "s": self.shapes0.copy(),
                           "w": self.weights0.copy()}
        st = self._state
        st["t"][envs] = 0.0
        st["c"][envs] = self.centres0[envs]
        st["s"][envs] = self.shapes0[envs]
        st["w"][envs] = self.weights0[envs]
        self._known = None  # the last evaluation at the agents (see level_set)

    def _rates(self, c: np.ndarray, s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = self.flow.velocity(c, t)
        j = self.flow.velocity_gradient(c, t)
        ds = j @ s + s @ np.swapaxes(j, -1, -2)
        if self.diffusivity > 0:
            ds = ds + 4.0 * self.diffusivity * np.eye(2)
        return u, ds

    def advance_numpy(self, t: np.ndarray) -> None:
        """The stored state forward to ``t`` (not before it) in numpy, by RK4 on substeps of at
        most ``max_step``, through the flow's ``velocity`` and ``velocity_gradient``; then the
        heights ``weights0 sqrt(det S0 / det S)``, which keep each puff's mass."""
        st = self._state
        while True:
            left = t - st["t"]
            todo = left > 1e-12
            if not todo.any():
                break
            h = np.where(todo, np.minimum(left, self.max_step), 0.0)
            c, s, t0 = st["c"], st["s"], st["t"]
            hc, hs = h[:, None, None], h[:, None, None, None]
            k1c, k1s = self._rates(c, s, t0)
            k2c, k2s = self._rates(c + 0.5 * hc * k1c, s + 0.5 * hs * k1s, t0 + 0.5 * h)
            k3c, k3s = self._rates(c + 0.5 * hc * k2c, s + 0.5 * hs * k2s, t0 + 0.5 * h)
            k4c, k4s = self._rates(c + hc * k3c, s + hs * k3s, t0 + h)
            st["c"] = c + hc / 6.0 * (k1c + 2 * k2c + 2 * k3c + k4c)
            st["s"] = s + hs / 6.0 * (k1s + 2 * k2s + 2 * k3s + k4s)
            st["t"] = np.where(todo, t0 + h, t0)

        def det(s):
            return s[..., 0, 0] * s[..., 1, 1] - s[..., 0, 1] * s[..., 1, 0]

        st["w"] = np.where(self.weights0 != 0.0, self.weights0 * np.sqrt(det(self.shapes0) / det(st["s"])), 0.0)

    def _advance(self, t: np.ndarray) -> None:
        st = self._state
        if self._compiled is not None:  # restarts, lockstep envs and RK4 in one compiled pass
            rates, params = self._compiled
            changed = advance_puffs(rates, st["c"], st["s"], st["w"], self.centres0, self.shapes0, self.weights0,
                                    st["t"], t, float(self.max_step), 4.0 * self.diffusivity, params, bool(self.shared))
        else:
            behind = t < st["t"] - 1e-12
            if behind.any():
                self.restart(np.flatnonzero(behind))
            changed = (t - st["t"] > 1e-12).any()
            if changed:
                self.advance_numpy(t)
        if changed:
            self._known = None

    def puffs_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centres ``(E, M, 2)``, shapes ``(E, M, 2, 2)`` and heights ``(E, M)`` at times ``t``."""
        self._advance(np.ascontiguousarray(t, dtype=np.float64))
        st = self._state
        return st["c"], st["s"], st["w"]

    def evaluate(self, points: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``C`` ``(E, K)`` and ``grad C`` ``(E, K, 2)`` at ``points`` ``(E, K, 2)`` and times ``t``."""
        c, s, w = self.puffs_at(t)
        conc, grad = puff_field(points, c, s, w, self.offset)
        # kept for level_set, which starts where the agents are: the staged step evaluates the field
        # there just before the target, and the projection then needs one evaluation fewer (the
        # fused step does both in one pass, kernels.carried._puff_sense_env)
        self._known = (np.array(points, dtype=np.float64), np.array(t, dtype=np.float64), conc.copy(), grad.copy())
        return conc, grad

    def level_set(self, points: np.ndarray, t: np.ndarray, c0: float, newton_steps: int,
                  max_step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nearest point ``(E, K, 2)`` of ``C = c0``, the distance ``(E, K)`` to it and the
        unit tangent ``(E, K, 2)`` there, by the Newton steps of
        :class:`swarm_env.targets.LevelSetTarget` (compiled,
        :func:`swarm_env.kernels.carried.puff_level_set`)."""
        t = np.ascontiguousarray(t, dtype=np.float64)
        c, s, w = self.puffs_at(t)
        return puff_level_set(points, t, c, s, w, self.offset, c0, newton_steps, max_step,
                              NOT_KNOWN if self._known is None else self._known)

    def frame_offset(self, t: np.ndarray) -> np.ndarray:
        """A carried field has no rigid frame: zero (prescribed targets do not apply to it)."""
        return np.zeros((np.shape(t)[0], 2))

    def centres_at(self, t: np.ndarray) -> np.ndarray:
        """The puff centres at ``t`` (what level-set coverage measures angles around)."""
        return self.puffs_at(t)[0]

    def env(self, e: int) -> PuffField:
        """A one-env copy of env ``e``, its puffs where they are now."""
        one = PuffField(self.centres0[e : e + 1], self.shapes0[e : e + 1], self.weights0[e : e + 1], self.flow,
                        self.offset, self.diffusivity, self.max_step,
                        None if self.blob_centres is None else self.blob_centres[e : e + 1].copy(), self.shared)
        one._state = {key: value[e : e + 1].copy() for key, value in self._state.items()}
        return one


def disk_of_puffs(centre: tuple[float, float], radius: float, spacing: float) -> np.ndarray:
    """Puff centres ``(M, 2)`` on a hexagonal lattice of ``spacing`` filling a disk: a round blob
    when each puff's width is about the spacing."""
    rows = int(np.ceil(radius / (spacing * np.sqrt(3) / 2)))
    pts = []
    for r in range(-rows, rows + 1):
        y = r * spacing * np.sqrt(3) / 2
        shift = 0.5 * spacing * (r % 2)
        for q in range(-rows - 1, rows + 2):
            x = q * spacing + shift
            if x * x + y * y <= radius * radius:
                pts.append((centre[0] + x, centre[1] + y))
    return np.asarray(pts)
