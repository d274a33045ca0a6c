"""The connected components of a level set ``C = c0`` (a boundary that splits and merges), and
how the swarm covers each one.

The superlevel set ``{C > c0}`` is sampled on a grid and split into 4-connected components (a
compiled flood fill); each component's boundary is the set of its cells with a neighbour outside,
and its length comes from the contour lines of ``C = c0`` (marching squares, ``contourpy``, which
matplotlib ships with). An agent belongs to the component nearest its nearest boundary point.

| key (per env) | meaning |
| --- | --- |
| ``components`` | number of components (loops, where each is simply connected) |
| ``components_tracked`` | components with at least one living agent within 5% |
| ``worst_component_coverage`` | the smallest coverage over components (0 for an untracked one) |
| ``boundary_length`` | total length of ``C = c0`` |
| ``component_agents``, ``component_coverage``, ``component_error``, ``component_length`` | per component, ``(E, MAX_COMPONENTS)``, largest first, NaN-padded |

A component's coverage is the fraction of its boundary cells within half a fair spacing
(``boundary_length / (2 N)``: the spacing if the ``N`` agents were spread evenly over every loop) of
an agent tracking it; its error is the mean relative error of the living agents assigned to it.
The grid spans ``box`` with ``resolution`` cells a side, so a loop thinner than a cell is missed.
"""

from __future__ import annotations

import numpy as np
from numba import njit

MAX_COMPONENTS = 4


@njit(cache=True)
def _label(mask):  # pragma: no cover - compiled
    """4-connected labels ``1..K`` of ``mask`` ``(R, R)`` (0 outside), by an explicit-stack flood fill."""
    rows, cols = mask.shape
    labels = np.zeros((rows, cols), np.int64)
    stack = np.empty((rows * cols, 2), np.int64)
    k = 0
    for i0 in range(rows):
        for j0 in range(cols):
            if not mask[i0, j0] or labels[i0, j0]:
                continue
            k += 1
            top = 0
            stack[0, 0], stack[0, 1] = i0, j0
            labels[i0, j0] = k
            while top >= 0:
                i, j = stack[top, 0], stack[top, 1]
                top -= 1
                for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                    a, b = i + di, j + dj
                    if 0 <= a < rows and 0 <= b < cols and mask[a, b] and not labels[a, b]:
                        labels[a, b] = k
                        top += 1
                        stack[top, 0], stack[top, 1] = a, b
    return labels


def level_set_components(world, c0: float, box: tuple[float, float, float, float], resolution: int) -> dict[str, np.ndarray]:
    """The table above for every env of ``world`` (2D), with relative error and nearest points
    from its sensing."""
    import contourpy

    e_count, n = world.num_envs, world.n_agents
    x = np.linspace(box[0], box[1], resolution)
    y = np.linspace(box[2], box[3], resolution)
    xx, yy = np.meshgrid(x, y)  # (R, R): row = y, column = x
    grid = np.broadcast_to(np.stack([xx.ravel(), yy.ravel()], -1), (e_count, resolution * resolution, 2))
    c, _ = world.field.evaluate(np.ascontiguousarray(grid), world.t)
    out = {key: np.zeros(e_count) for key in ("components", "components_tracked", "worst_component_coverage", "boundary_length")}
    for key in ("component_agents", "component_coverage", "component_error", "component_length"):
        out[key] = np.full((e_count, MAX_COMPONENTS), np.nan)
    cell = np.array([(box[1] - box[0]) / (resolution - 1), (box[3] - box[2]) / (resolution - 1)])
    s = world.sensing
    for e in range(e_count):
        field_e = c[e].reshape(resolution, resolution)
        mask = field_e > c0
        labels = _label(mask)
        k = int(labels.max())
        out["components"][e] = k
        if k == 0:
            continue
        inside = labels > 0
        edge = inside.copy()
        edge[1:-1, 1:-1] = inside[1:-1, 1:-1] & ~(inside[:-2, 1:-1] & inside[2:, 1:-1] & inside[1:-1, :-2] & inside[1:-1, 2:])
        edge_idx = np.argwhere(edge)
        edge_xy = np.stack([x[edge_idx[:, 1]], y[edge_idx[:, 0]]], -1)
        edge_label = labels[edge_idx[:, 0], edge_idx[:, 1]]
        # lengths: each contour line goes to the component of the edge cell nearest its first vertex
        lengths = np.zeros(k + 1)
        for line in contourpy.contour_generator(x, y, field_e).lines(c0):
            if len(line) < 2:
                continue
            owner = edge_label[np.argmin(np.sum((edge_xy - line[0]) ** 2, -1))]
            lengths[owner] += np.sum(np.linalg.norm(np.diff(line, axis=0), axis=-1))
        total = lengths.sum()
        out["boundary_length"][e] = total
        alive = world.alive[e]
        err = s.relative_error[e]
        near = s.sample.nearest[e]
        d2 = np.sum((near[:, None, :] - edge_xy[None]) ** 2, -1)  # (N, edge cells)
        owner = edge_label[np.argmin(d2, axis=1)]
        tracking = alive & (err < 0.05)
        radius = total / (2 * n) if total > 0 else np.inf
        pos = world.positions[e]
        order = np.argsort(-lengths[1:]) + 1  # largest first
        coverages = []
        for slot, comp in enumerate(order):
            cells = edge_xy[edge_label == comp]
            members = tracking & (owner == comp)
            if members.any() and len(cells):
                dist = np.sqrt(np.min(np.sum((cells[:, None, :] - pos[members][None]) ** 2, -1), axis=1))
                cov = float(np.mean(dist <= max(radius, float(cell.max()))))
            else:
                cov = 0.0
            coverages.append(cov)
            if slot < MAX_COMPONENTS:
                assigned = alive & (owner == comp)
                out["component_agents"][e, slot] = int(members.sum())
                out["component_coverage"][e, slot] = cov
                out["component_error"][e, slot] = float(err[assigned].mean()) if assigned.any() else np.nan
                out["component_length"][e, slot] = lengths[comp]
        out["components_tracked"][e] = sum(1 for comp in order if (tracking & (owner == comp)).any())
        out["worst_component_coverage"][e] = min(coverages)
    return out
