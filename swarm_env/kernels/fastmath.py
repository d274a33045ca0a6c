"""Bit casts, exp and tanh in plain arithmetic (loops over points vectorise)."""
from __future__ import annotations

import math

import numpy as np
from llvmlite import ir as llvm_ir
from numba import types as nb_types
from numba.extending import intrinsic

from swarm_env.kernels.build import kernel


@intrinsic
def _bits_to_float(typingctx, bits):  # pragma: no cover - compiled
    """Reinterpret the 64 bits of an int64 as a float64 (an LLVM bitcast)."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], llvm_ir.DoubleType())

    return nb_types.float64(nb_types.int64), codegen


@intrinsic
def _float_to_bits(typingctx, x):  # pragma: no cover - compiled
    """The 64 bits of a float64 as an int64 (an LLVM bitcast): for ``x >= 0`` they sort as ``x`` does."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], llvm_ir.IntType(64))

    return nb_types.int64(nb_types.float64), codegen


_LOG2E = 1.4426950408889634


_LN2_HI = 6.93147180369123816490e-01  # ln 2 split in two (Cody and Waite) for an exact reduction


_LN2_LO = 1.90821492927058770002e-10


@kernel(inline="always")
def _exp(x):  # pragma: no cover - compiled
    """``exp(x)`` to within 1 ulp of ``math.exp`` on ``[-708, 709]`` (checked in the tests), in
    plain arithmetic so that loops over points vectorise (``math.exp`` is a library call the
    compiler cannot vectorise without Intel's SVML). ``x = n ln 2 + r`` with ``|r| <= ln 2 / 2``,
    ``exp(r)`` by its Taylor series to ``r^13`` (truncation below 1e-17), times ``2^n`` built from
    its bits. Arguments are clamped to ``[-708, 709]``: below, the result is < 1e-307 instead of
    a subnormal."""
    x = min(max(x, -708.0), 709.0)
    n = math.floor(x * _LOG2E + 0.5)
    r = (x - n * _LN2_HI) - n * _LN2_LO
    p = 1.0 / 6227020800.0
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    return p * _bits_to_float((np.int64(n) + 1023) << 52)


@kernel(inline="always")
def _tanh(y):  # pragma: no cover - compiled
    """``tanh(y) = sign(y) (1 - 2 / (exp(2 |y|) + 1))`` with :func:`_exp`: within a few 1e-16
    of ``math.tanh`` in absolute terms (checked in the tests), which is the accuracy ``C`` is
    used at; exactly +-1 beyond ``|y| = 20``."""
    t = 1.0 - 2.0 / (_exp(2.0 * min(abs(y), 20.0)) + 1.0)
    return t if y >= 0.0 else -t
