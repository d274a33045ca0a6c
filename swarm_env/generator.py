"""Initial states: where the agents start and which field a reset draws (Jumanji's "generator")."""

from __future__ import annotations

import numpy as np

from swarm_env.config import WorldConfig
from swarm_env.fields import BumpField, RandomBumpGenerator, paper_field, paper_translation
from swarm_env.targets import CircleTarget, CurveTarget, LevelSetTarget, Target


def make_field(config: WorldConfig, num_envs: int) -> BumpField:
    """The field of ``config`` for ``num_envs`` envs (random fields are filled in at reset)."""
    motion = config.field_motion
    if motion is None and config.A0 != 0.0:
        motion = paper_translation(config.A0, config.dim)
    field = paper_field(config.dim, num_envs, motion)
    if config.field_kind == "random":
        m = config.n_bumps
        field.centres = np.zeros((num_envs, m, config.dim))
        field.sigma = np.ones((num_envs, m))
        field.weights = np.ones((num_envs, m))
    field.sigma = field.sigma * config.sigma
    field.offset = config.offset
    return field


def make_target(config: WorldConfig) -> Target:
    """The target boundary of ``config``."""
    origin = (0.0,) * config.dim
    if config.target in ("circle", "sphere"):
        return CircleTarget(radius=config.target_radius, centre=origin, expansion_speed=config.v0)
    if config.target == "curve":
        return CurveTarget(radius=config.target_radius, centre=origin)
    return LevelSetTarget(c0=config.c0, scale_length=config.level_scale, dim=config.dim)


def resample_field(config: WorldConfig, field: BumpField, rng: np.random.Generator, envs: np.ndarray) -> None:
    """Draw new random bumps for the envs in ``envs`` (a no-op for the paper's field)."""
    if config.field_kind != "random" or envs.size == 0:
        return
    generator = RandomBumpGenerator(n_bumps=config.n_bumps)
    centres, sigma, weights = generator.sample(rng, envs.size, config.dim)
    field.centres[envs] = centres
    field.sigma[envs] = sigma * config.sigma
    field.weights[envs] = weights


def start_positions(
    config: WorldConfig, field: BumpField, rng: np.random.Generator, envs: np.ndarray
) -> np.ndarray:
    """Start positions ``(len(envs), N, dim)``.

    | start | positions |
    | --- | --- |
    | ``points`` | ``start_points`` as given |
    | ``ring`` | ``N`` agents evenly on a circle of ``start_radius``, agent 0 at ``start_angle`` (2D) |
    | ``sphere_grid`` | the periodic ``ns x nr`` grid ``start_radius (cos a cos b, cos a sin b, sin a)``, ``a = 2 pi s/ns``, ``b = 2 pi r/nr`` |
    | ``curve`` | ``N`` agents on the curve of eq. (exquisite) scaled to ``start_radius``, at ``phi = 2 pi (i + 1/4) / N`` |
    | ``random_ring`` | a ring of ``start_radius`` around the highest bump, rotated at random |

    ``start_jitter`` adds Gaussian noise of that standard deviation, drawn from ``rng``.
    """
    count, n, dim = envs.size, config.n_agents, config.dim
    if config.start == "points":
        base = np.broadcast_to(np.asarray(config.start_points, dtype=float), (count, n, dim)).copy()
    elif config.start == "ring":
        angle = config.start_angle + 2 * np.pi * np.arange(n) / n
        ring = config.start_radius * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        if dim == 3:
            ring = np.concatenate([ring, np.zeros((n, 1))], axis=-1)
        base = np.broadcast_to(ring, (count, n, dim)).copy()
    elif config.start == "sphere_grid":
        ns, nr = config.grid_shape  # validated
        a = 2 * np.pi * np.arange(ns) / ns
        b = 2 * np.pi * np.arange(nr) / nr
        aa, bb = np.meshgrid(a, b, indexing="ij")
        pts = np.stack([np.cos(aa) * np.cos(bb), np.cos(aa) * np.sin(bb), np.sin(aa)], axis=-1)
        base = np.broadcast_to(config.start_radius * pts.reshape(n, 3), (count, n, dim)).copy()
    elif config.start == "curve":
        from swarm_env.targets import viviani_curve

        # a quarter-spacing phase: the curve crosses itself at phi = 0 and pi (Viviani's figure
        # eight), and agents i and i + n/2 would otherwise start on the same point
        phi = 2 * np.pi * (np.arange(n) + 0.25) / n
        base = np.broadcast_to(config.start_radius * viviani_curve(phi)[0], (count, n, dim)).copy()
    else:  # random_ring
        centres = field.centres[envs]
        tallest = centres[np.arange(count), _tallest_bump(field, envs)]
        angle = rng.uniform(0, 2 * np.pi, (count, 1)) + 2 * np.pi * np.arange(n) / n
        ring = config.start_radius * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        if dim == 3:
            ring = np.concatenate([ring, np.zeros((count, n, 1))], axis=-1)
        base = tallest[:, None, :] + ring
    if config.start_jitter > 0:
        base = base + rng.normal(0.0, config.start_jitter, base.shape)
    return base


def _tallest_bump(field: BumpField, envs: np.ndarray) -> np.ndarray:
    """Index of the bump whose centre has the highest ``F`` (the start of a random-field run)."""
    centres = field.centres[envs]
    diff = centres[:, :, None, :] - centres[:, None, :, :]
    sq = np.sum(diff * diff, axis=-1)
    s2 = field.sigma[envs] ** 2
    f = np.sum(field.weights[envs][:, None, :] * np.exp(-sq / s2[:, None, :]), axis=-1)
    return np.argmax(f, axis=-1)
