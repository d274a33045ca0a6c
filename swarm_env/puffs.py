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

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from swarm_env.flows import Flow
from swarm_env.kernels.build import _renamed, pick


def _puff_sum(points, centres, shapes, weights, offset, c_out, grad_out):  # pragma: no cover - compiled
    """``C = tanh(F - offset)`` and ``grad C`` of the puffs at ``points`` ``(E, K, 2)``:
    ``F = sum_m w_m exp(-d^T S_m^-1 d)``, ``grad F = sum_m -2 w_m exp(...) S_m^-1 d``,
    ``d = x - c_m``; zero-height puffs (padding) are skipped. Envs in parallel (each env's sums
    in the same order either way)."""
    for e in prange(points.shape[0]):
        for k in range(points.shape[1]):
            c_out[e, k] = 0.0
            grad_out[e, k, 0] = 0.0
            grad_out[e, k, 1] = 0.0
        for m in range(centres.shape[1]):
            w = weights[e, m]
            if w == 0.0:
                continue
            a, b, d = shapes[e, m, 0, 0], shapes[e, m, 0, 1], shapes[e, m, 1, 1]
            det = a * d - b * b
            i00, i01, i11 = d / det, -b / det, a / det
            cx, cy = centres[e, m, 0], centres[e, m, 1]
            for k in range(points.shape[1]):
                dx = points[e, k, 0] - cx
                dy = points[e, k, 1] - cy
                sx = i00 * dx + i01 * dy
                sy = i01 * dx + i11 * dy
                bump = w * math.exp(-(dx * sx + dy * sy))
                c_out[e, k] += bump
                grad_out[e, k, 0] -= 2.0 * bump * sx
                grad_out[e, k, 1] -= 2.0 * bump * sy
        for k in range(points.shape[1]):
            cq = math.tanh(c_out[e, k] - offset)
            c_out[e, k] = cq
            grad_out[e, k, 0] *= 1.0 - cq * cq
            grad_out[e, k, 1] *= 1.0 - cq * cq


# plain njit, without the kernels' FMA contraction: the sums keep the bits they always had
_puff_sum_serial = njit(cache=True, nogil=True)(_puff_sum)
_puff_sum_parallel = njit(cache=True, nogil=True, parallel=True)(_renamed(_puff_sum, "_parallel"))


@dataclass
class PuffField:
    """A batched puff field: ``centres0`` ``(E, M, 2)``, ``shapes0`` ``(E, M, 2, 2)`` and
    ``weights0`` ``(E, M)`` at ``t = 0``, carried by ``flow``.

    The state is integrated forward on demand: :meth:`evaluate` at times later than the stored
    state's advances it; an earlier time (a render of the past) integrates again from ``t = 0``.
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
    _state: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.restart(np.arange(self.centres0.shape[0]))

    @property
    def dim(self) -> int:
        return 2

    def restart(self, envs: np.ndarray) -> None:
        """Set the puffs of ``envs`` back to their state at ``t = 0``."""
        if not self._state:
            self._state = {"t": np.zeros(self.centres0.shape[0]), "c": self.centres0.copy(), "s": self.shapes0.copy()}
        self._state["t"][envs] = 0.0
        self._state["c"][envs] = self.centres0[envs]
        self._state["s"][envs] = self.shapes0[envs]
        self._state.pop("w", None)  # the heights of the state, computed on first use

    def _rates(self, c: np.ndarray, s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = self.flow.velocity(c, t)
        j = self.flow.velocity_gradient(c, t)
        ds = j @ s + s @ np.swapaxes(j, -1, -2)
        if self.diffusivity > 0:
            ds = ds + 4.0 * self.diffusivity * np.eye(2)
        return u, ds

    def _advance(self, t: np.ndarray) -> None:
        st = self._state
        if np.any(t < st["t"] - 1e-12):
            self.restart(np.flatnonzero(t < st["t"] - 1e-12))
        while True:
            left = t - st["t"]
            todo = left > 1e-12
            if not todo.any():
                return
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
            st.pop("w", None)

    def puffs_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centres ``(E, M, 2)``, shapes ``(E, M, 2, 2)`` and heights ``(E, M)`` at times ``t``."""
        self._advance(np.asarray(t, dtype=float))
        st = self._state
        if "w" not in st:  # once per state: a step evaluates the puffs five times at one time
            st["w"] = self.weights0 * np.sqrt(np.linalg.det(self.shapes0) / np.linalg.det(st["s"]))
        return st["c"], st["s"], st["w"]

    def evaluate(self, points: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``C`` ``(E, K)`` and ``grad C`` ``(E, K, 2)`` at ``points`` ``(E, K, 2)`` and times ``t``."""
        c, s, w = self.puffs_at(t)
        points = np.ascontiguousarray(points, dtype=np.float64)
        conc = np.empty(points.shape[:2])
        grad = np.empty(points.shape)
        pick(_puff_sum_serial, _puff_sum_parallel, points.shape[0], points.shape[1])(
            points, c, s, w, float(self.offset), conc, grad
        )
        return conc, grad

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
                        None if self.blob_centres is None else self.blob_centres[e : e + 1].copy())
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
