"""How every kernel is compiled, and which of its two builds runs.

| name | what |
| --- | --- |
| :data:`FLAGS` | the numba flags of every kernel (on-disk cache, no GIL, FMA contraction only) |
| :func:`kernel` | ``njit(**FLAGS)`` under a name that carries :data:`DIGEST` |
| :func:`serial_and_parallel` | the serial and the ``prange``-parallel build of one batch kernel |
| :func:`with_globals` | one source with a stage injected (the fused schedules of :mod:`~swarm_env.kernels.step`) |
| :func:`pick` | the build for a batch of ``e`` envs of ``k`` points (:data:`PARALLEL_THRESHOLD`) |

Threading layer: numba's default (TBB if installed, else OpenMP, else workqueue). The fused step
is one parallel region, where OpenMP ran fastest and steadiest on the README's 2-core machine, also
under PPO with torch in the same process. The staged path (curve targets, level sets of bump fields) has
several regions and suffers more from OpenMP's spinning threads when other processes compete: set
``NUMBA_THREADING_LAYER=workqueue`` on a machine that is always shared. Figures are in
``benchmarks/README.md``.

numba's on-disk cache checks only the source file a function is defined in, but the stages of one
module are compiled into the schedules of another (:mod:`swarm_env.kernels.step` inlines them all).
So every kernel's cached name carries :data:`DIGEST`, a hash of the whole package's source: an
edit anywhere in it recompiles everything, and the caches of older sources are deleted.
"""

from __future__ import annotations

import hashlib
import types
from collections.abc import Callable
from pathlib import Path

from numba import njit

#: Below this many (env, point) pairs, or with one env, the serial build runs. The fused step
#: gains from two threads from a few envs of 25 agents up, so the bar is low.
PARALLEL_THRESHOLD = 128

#: Every kernel is compiled with these flags: ``contract`` lets the compiler fuse ``a * b + c``
#: into one FMA instruction (more accurate, not less); nothing is reordered, so results do not
#: depend on vector width or on which kernel ran.
FLAGS = {"cache": True, "nogil": True, "fastmath": {"contract"}}


_HERE = Path(__file__).parent
#: The first 12 hex digits of the SHA-256 of the package's source files (in name order).
DIGEST = hashlib.sha256(b"".join(p.read_bytes() for p in sorted(_HERE.glob("*.py")))).hexdigest()[:12]


def _drop_stale_caches() -> None:
    """Delete the in-tree cache files of kernels compiled from an older source of the package."""
    for path in (_HERE / "__pycache__").glob("*.nb[ic]"):
        if DIGEST not in path.name:
            path.unlink(missing_ok=True)


_drop_stale_caches()


def _renamed(fn: Callable, suffix: str) -> Callable:
    """A copy of ``fn`` under another name. numba's on-disk cache is keyed by the function's
    name, not by the compile flags, so the serial and parallel builds of one source need two
    names or the second would load the first from the cache."""
    copy = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = fn.__qualname__ + suffix
    copy.__doc__ = fn.__doc__
    return copy


def with_globals(fn: Callable, name: str, **names) -> Callable:
    """A copy of ``fn`` named ``name`` whose globals also hold ``names``: how one source becomes
    several kernels, each calling the stage it was built with (give each its own ``name``, for
    the on-disk cache)."""
    copy = types.FunctionType(fn.__code__, {**fn.__globals__, **names}, name, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = name
    copy.__doc__ = fn.__doc__
    return copy


def kernel(fn: Callable | None = None, **options):
    """``njit(**FLAGS, **options)`` of ``fn`` renamed with :data:`DIGEST` (see the module
    docstring); as ``@kernel`` or ``@kernel(inline="always")``."""

    def build(f: Callable) -> Callable:
        return njit(**{**FLAGS, **options})(_renamed(f, "_" + DIGEST))

    return build if fn is None else build(fn)


def serial_and_parallel(fn: Callable) -> tuple[Callable, Callable]:
    """The batch kernel ``fn`` (a loop ``for e in prange(E)``) compiled twice from one source:
    serial, and parallel over envs."""
    return kernel(fn), kernel(_renamed(fn, "_parallel"), parallel=True)


def pick(serial: Callable, parallel: Callable, e: int, k: int) -> Callable:
    """The parallel build for at least :data:`PARALLEL_THRESHOLD` (env, point) pairs over more
    than one env, else the serial one."""
    return parallel if e * k >= PARALLEL_THRESHOLD and e > 1 else serial
