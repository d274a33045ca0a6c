"""Flows that carry a concentration: the velocity ``u(x, t)`` and its gradient.

| flow | stream function | paper |
| --- | --- | --- |
| :class:`DoubleGyre` | ``psi = A sin(pi f(x, t)) sin(pi y)``, ``f = a(t) x^2 + b(t) x``, ``a = eps sin(w t)``, ``b = 1 - 2 eps sin(w t)`` on ``[0, 2] x [0, 1]`` | the time-periodic double gyre of Shadden, Lekien and Marsden (2005), tracked by locally sensing robots in Hsieh, Forgoston, Mather and Schwartz (ICRA 2012) |

``u = -d psi / dy``, ``v = d psi / dx``: the flow is incompressible (``tr grad u = 0``). Any object
with ``velocity(points, t)`` and ``velocity_gradient(points, t)`` (the :class:`Flow` protocol) can
drive :class:`swarm_env.puffs.PuffField`, whose puffs then advance in numpy. A flow that also has
``compiled()``, returning a compiled ``rates(x, y, t, params)`` and its ``params`` (see
:mod:`swarm_env.kernels.carried`), advances them in one compiled pass instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from swarm_env.kernels.carried import double_gyre_rates


class Flow(Protocol):
    """A 2D velocity field: ``points`` ``(E, K, 2)``, ``t`` ``(E,)``."""

    def velocity(self, points: np.ndarray, t: np.ndarray) -> np.ndarray:
        """``u`` at ``points``, ``(E, K, 2)``."""
        ...

    def velocity_gradient(self, points: np.ndarray, t: np.ndarray) -> np.ndarray:
        """``J[..., i, j] = d u_i / d x_j`` at ``points``, ``(E, K, 2, 2)``."""
        ...


@dataclass(frozen=True)
class DoubleGyre:
    """The time-periodic double gyre (table above); the defaults ``A = 0.1``, ``eps = 0.25``,
    ``omega = 2 pi / 10`` are the usual ones (period 10)."""

    A: float = 0.1
    eps: float = 0.25
    omega: float = 2 * math.pi / 10

    def compiled(self) -> tuple:
        """The compiled form: :func:`swarm_env.kernels.carried.double_gyre_rates` and its
        parameters ``(A, eps, omega)``."""
        return double_gyre_rates, np.array([self.A, self.eps, self.omega])

    def _f(self, x: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = self.eps * np.sin(self.omega * t)[:, None]
        a, b = s, 1.0 - 2.0 * s
        return a * x * x + b * x, 2.0 * a * x + b, 2.0 * a

    def velocity(self, points: np.ndarray, t: np.ndarray) -> np.ndarray:
        x, y = points[..., 0], points[..., 1]
        f, fx, _ = self._f(x, t)
        pa = math.pi * self.A
        u = -pa * np.sin(math.pi * f) * np.cos(math.pi * y)
        v = pa * np.cos(math.pi * f) * np.sin(math.pi * y) * fx
        return np.stack([u, v], axis=-1)

    def velocity_gradient(self, points: np.ndarray, t: np.ndarray) -> np.ndarray:
        x, y = points[..., 0], points[..., 1]
        f, fx, fxx = self._f(x, t)
        p2a, pa = math.pi * math.pi * self.A, math.pi * self.A
        sf, cf, sy, cy = np.sin(math.pi * f), np.cos(math.pi * f), np.sin(math.pi * y), np.cos(math.pi * y)
        ux = -p2a * cf * fx * cy
        uy = p2a * sf * sy
        vx = -p2a * sf * fx * fx * sy + pa * cf * sy * fxx
        vy = p2a * cf * cy * fx
        return np.stack([np.stack([ux, uy], -1), np.stack([vx, vy], -1)], axis=-2)
