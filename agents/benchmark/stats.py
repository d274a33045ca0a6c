"""Interval estimates for the benchmark, after Agarwal et al. (2021), "Deep RL at the edge of the
statistical precipice" (NeurIPS), with the resampling of :func:`scipy.stats.bootstrap`.

| function | statistic | interval |
| --- | --- | --- |
| :func:`mean_interval` | the mean of one task's episodes | BCa bootstrap over the episodes |
| :func:`aggregate_interval` | :func:`iqm`, :func:`mean`, :func:`optimality_gap` of normalised scores over every (task, episode) | stratified bootstrap: each task's episodes resampled on their own |
| :func:`improvement_interval` | :func:`probability_of_improvement` of X over Y, averaged over tasks | stratified bootstrap of both policies' episodes |
| :func:`normalised_scores` | a task's per-episode scores: 0 at the random policy, 1 at the best scripted law, on log error | |

Definitions (Agarwal et al., Sec. 4 and 5): the interquartile mean (IQM) is the mean of the
middle 50% of the pooled scores (25% trimmed from each end); the optimality gap is the mean of
``max(0, gamma - score)`` with ``gamma = 1``; the probability of improvement of X over Y is
``1/M sum_m P(X_m > Y_m)``, each term the Mann-Whitney U statistic of the task's samples over
``n * m`` (ties count one half). Here a task's samples are its held-out episodes, not training
seeds: the intervals say how sure the figure is over the benchmark's start distribution, for the
policy as shipped.

:func:`scipy.stats.bootstrap`, given one sample per task and a statistic of several samples,
resamples each sample on its own: that is the stratified bootstrap. A sample whose values are
all equal has a zero-width interval (the bootstrap distribution is a point), handled here
because BCa is undefined there.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

#: Resamples of every bootstrap (the percentile intervals' Monte Carlo error is about 0.005 in
#: coverage at 2000; Agarwal et al. use 2000 for their figures too).
N_RESAMPLES = 2000
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Interval:
    """A point estimate with its ``CONFIDENCE`` interval ``[low, high]``."""

    estimate: float
    low: float
    high: float

    def as_dict(self) -> dict[str, float]:
        return {"estimate": self.estimate, "low": self.low, "high": self.high}

    @property
    def width(self) -> float:
        return self.high - self.low


def _constant(samples: Sequence[np.ndarray]) -> bool:
    return all(np.all(s == s[0]) for s in samples)


def _bootstrap(samples: Sequence[np.ndarray], statistic, estimate: float, seed: int, method: str) -> Interval:
    if _constant(samples):  # the bootstrap distribution is a point
        return Interval(estimate, estimate, estimate)
    res = stats.bootstrap(
        tuple(samples), statistic, n_resamples=N_RESAMPLES, vectorized=True, axis=-1,
        confidence_level=CONFIDENCE, method=method, rng=np.random.default_rng(seed),
    )
    low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    if not (np.isfinite(low) and np.isfinite(high)):  # BCa's acceleration undefined: fall back
        return _bootstrap(samples, statistic, estimate, seed, "percentile") if method != "percentile" else Interval(estimate, estimate, estimate)
    return Interval(estimate, min(low, estimate), max(high, estimate))


def _checked(values: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"{what} must be a non-empty 1D sequence of numbers, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{what} must be finite, got {x[~np.isfinite(x)][:3].tolist()} among them")
    return x


def mean_interval(values: Sequence[float] | np.ndarray, seed: int = 0) -> Interval:
    """The mean of ``values`` (one task's episodes) with its BCa bootstrap interval."""
    x = _checked(values, "values")
    return _bootstrap([x], lambda s, axis=-1: np.mean(s, axis=axis), float(x.mean()), seed, "BCa")


# ------------------------------------------------------------------------- across tasks
def iqm(scores: np.ndarray, axis: int = -1) -> np.ndarray:
    """Interquartile mean: the mean of the middle 50% (``scipy.stats.trim_mean(x, 0.25)``)."""
    return stats.trim_mean(scores, 0.25, axis=axis)


def mean(scores: np.ndarray, axis: int = -1) -> np.ndarray:
    return np.mean(scores, axis=axis)


def optimality_gap(scores: np.ndarray, axis: int = -1, gamma: float = 1.0) -> np.ndarray:
    """Mean of ``max(0, gamma - score)``: how far the scores fall short of ``gamma``."""
    return np.mean(np.maximum(gamma - scores, 0.0), axis=axis)


AGGREGATES = {"iqm": iqm, "mean": mean, "optimality_gap": optimality_gap}


def aggregate_interval(task_scores: Sequence[np.ndarray], name: str, seed: int = 0) -> Interval:
    """:data:`AGGREGATES` ``name`` of the pooled normalised scores, one array of episodes per
    task, with its stratified-bootstrap percentile interval."""
    if name not in AGGREGATES:
        raise ValueError(f"unknown aggregate {name!r}; expected one of: {', '.join(AGGREGATES)}")
    samples = [_checked(s, "each task's scores") for s in task_scores]
    if not samples:
        raise ValueError("aggregate_interval needs the scores of at least one task")
    fn = AGGREGATES[name]

    def statistic(*resampled: np.ndarray, axis: int = -1) -> np.ndarray:
        return fn(np.concatenate(resampled, axis=-1), axis=-1)

    return _bootstrap(samples, statistic, float(statistic(*samples)), seed, "percentile")


def _p_greater(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) + P(X = Y) / 2 of two samples along the last axis (batched)."""
    xs, ys = x[..., :, None], y[..., None, :]
    return np.mean((xs > ys) + 0.5 * (xs == ys), axis=(-2, -1))


def probability_of_improvement(x_tasks: Sequence[np.ndarray], y_tasks: Sequence[np.ndarray]) -> float:
    """``1/M sum_m P(X_m > Y_m)`` over the tasks' samples (higher is better)."""
    return float(np.mean([_p_greater(np.asarray(x), np.asarray(y)) for x, y in zip(x_tasks, y_tasks, strict=True)]))


def improvement_interval(x_tasks: Sequence[np.ndarray], y_tasks: Sequence[np.ndarray], seed: int = 0) -> Interval:
    """:func:`probability_of_improvement` of X over Y with its stratified-bootstrap interval
    (every task's sample of each policy resampled on its own)."""
    if len(x_tasks) != len(y_tasks) or not x_tasks:
        raise ValueError(f"both policies need samples on the same tasks, got {len(x_tasks)} and {len(y_tasks)}")
    xs = [_checked(s, "X's scores") for s in x_tasks]
    ys = [_checked(s, "Y's scores") for s in y_tasks]
    m = len(xs)

    def statistic(*resampled: np.ndarray, axis: int = -1) -> np.ndarray:
        return np.mean([_p_greater(resampled[k], resampled[m + k]) for k in range(m)], axis=0)

    return _bootstrap([*xs, *ys], statistic, probability_of_improvement(xs, ys), seed, "percentile")


#: Errors below this count as this (a log score needs a positive error).
ERROR_FLOOR = 1e-9


def normalised_scores(errors: np.ndarray, random_error: float, best_error: float) -> np.ndarray:
    """Per-episode normalised score of an error metric (lower is better), on a log scale:
    ``log(random / error) / log(random / best)``: 0 at the random policy's mean error on the
    task, 1 at the best scripted law's, above 1 better than it. The scale is logarithmic because
    the errors span orders of magnitude (0.01% to 60%): on a linear one every policy within a few
    percent of the boundary would score 1.00, and halving the best law's error would add 0.01."""
    if not (np.isfinite(random_error) and np.isfinite(best_error) and random_error > best_error > 0):
        raise ValueError(f"the random policy's error ({random_error}) must exceed the best law's ({best_error}) > 0 to normalise")
    x = np.maximum(np.asarray(errors, dtype=np.float64), ERROR_FLOOR)
    return np.log(random_error / x) / np.log(random_error / best_error)
