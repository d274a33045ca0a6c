"""How every kernel is compiled, and which of its two builds runs.

| name | what |
| --- | --- |
| :data:`FLAGS` | the numba flags of every kernel (on-disk cache, no GIL, FMA contraction only) |
| :func:`serial_and_parallel` | the serial and the ``prange``-parallel build of one batch kernel |
| :func:`pick` | the build for a batch of ``e`` envs of ``k`` points (:data:`PARALLEL_THRESHOLD`) |

Threading layer: numba's default (TBB if installed, else OpenMP, else workqueue). The fused step
is one parallel region, where OpenMP ran fastest and steadiest on the README's 2-core machine, also
under PPO with torch in the same process. The staged path (curve and level-set targets) has
several regions and suffers more from OpenMP's spinning threads when other processes compete: set
``NUMBA_THREADING_LAYER=workqueue`` on a machine that is always shared. Figures are in
``benchmarks/README.md``.
"""

from __future__ import annotations

import types
from collections.abc import Callable

from numba import njit

#: Below this many (env, point) pairs, or with one env, the serial build runs. The fused step
#: gains from two threads from a few envs of 25 agents up, so the bar is low.
PARALLEL_THRESHOLD = 128

#: Every kernel is compiled with these flags: ``contract`` lets the compiler fuse ``a * b + c``
#: into one FMA instruction (more accurate, not less); nothing is reordered, so results do not
#: depend on vector width or on which kernel ran.
FLAGS = {"cache": True, "nogil": True, "fastmath": {"contract"}}


def _renamed(fn: Callable, suffix: str) -> Callable:
    """A copy of ``fn`` under another name. numba's on-disk cache is keyed by the function's
    name, not by the compile flags, so the serial and parallel builds of one source need two
    names or the second would load the first from the cache."""
    copy = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = fn.__qualname__ + suffix
    copy.__doc__ = fn.__doc__
    return copy


def serial_and_parallel(fn: Callable) -> tuple[Callable, Callable]:
    """The batch kernel ``fn`` (a loop ``for e in prange(E)``) compiled twice from one source:
    serial, and parallel over envs."""
    return njit(**FLAGS)(fn), njit(**FLAGS, parallel=True)(_renamed(fn, "_parallel"))


def pick(serial: Callable, parallel: Callable, e: int, k: int) -> Callable:
    """The parallel build for at least :data:`PARALLEL_THRESHOLD` (env, point) pairs over more
    than one env, else the serial one."""
    return parallel if e * k >= PARALLEL_THRESHOLD and e > 1 else serial
