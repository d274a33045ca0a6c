"""Ring and grid links (re-linking around dead agents) and proximity neighbours."""

import numpy as np
import pytest

from swarm_env.kernels import CELL_LIST_THRESHOLD
from swarm_env.parts import GridLinks, RingLinks
from swarm_env.topology import grid_links, proximity, ring_links


def _ring_reference(alive_row):
    live = np.flatnonzero(alive_row)
    out = {}
    for pos, i in enumerate(live):
        m = live.size
        out[i] = [live[(pos - 2) % m], live[(pos - 1) % m], live[(pos + 1) % m], live[(pos + 2) % m]]
    return out


@pytest.mark.parametrize("seed", range(5))
def test_ring_links_skip_dead_agents(seed):
    rng = np.random.default_rng(seed)
    alive = rng.random((3, 11)) > 0.35
    alive[:, 0] = True
    got = ring_links(alive)
    for e in range(3):
        for i, expected in _ring_reference(alive[e]).items():
            assert list(got[e, i]) == expected


def test_full_ring_is_i_minus_2_to_i_plus_2():
    got = ring_links(np.ones((1, 7), bool))[0]
    for i in range(7):
        assert list(got[i]) == [(i - 2) % 7, (i - 1) % 7, (i + 1) % 7, (i + 2) % 7]


def test_grid_links_on_full_grid_and_with_a_dead_agent():
    ns, nr = 4, 5
    alive = np.ones((1, ns * nr), bool)
    g = grid_links(alive, (ns, nr))[0]
    s, r = 1, 3
    i = s * nr + r
    expected = [
        ((s - 2) % ns) * nr + r, ((s - 1) % ns) * nr + r, ((s + 1) % ns) * nr + r, ((s + 2) % ns) * nr + r,
        s * nr + (r - 2) % nr, s * nr + (r - 1) % nr, s * nr + (r + 1) % nr, s * nr + (r + 2) % nr,
        ((s + 1) % ns) * nr + (r + 1) % nr, ((s + 1) % ns) * nr + (r - 1) % nr,
        ((s - 1) % ns) * nr + (r + 1) % nr, ((s - 1) % ns) * nr + (r - 1) % nr,
    ]
    assert list(g[i]) == expected
    alive[0, (s + 1) * nr + r] = False  # kill the s+1 neighbour: s+1 becomes s+2, s+2 becomes s+3
    g2 = grid_links(alive, (ns, nr))[0]
    assert g2[i, 2] == ((s + 2) % ns) * nr + r
    assert g2[i, 3] == ((s + 3) % ns) * nr + r
    idx, mask = GridLinks(grid_shape=(ns, nr)).links(alive)
    assert not mask[0, (s + 1) * nr + r].any()  # a dead agent has no live links


def test_links_mask_self_links_when_too_few_agents():
    alive = np.array([[True, False, False]])
    _, mask = RingLinks().links(alive)
    assert not mask[0, 0].any()


def _brute_knn(pos, alive, k, radius):
    n = pos.shape[0]
    result = []
    for i in range(n):
        if not alive[i]:
            result.append([])
            continue
        d = [(np.linalg.norm(pos[i] - pos[j]), j) for j in range(n) if j != i and alive[j]]
        d = sorted(x for x in d if x[0] <= radius)[:k]
        result.append(d)
    return result


#: Agent counts of the brute-force comparison: all pairs (up to the threshold, the largest such
#: case at it) and the cell list (just above it, and well above).
BRUTE_FORCE_CASES = [
    (30, 2, True), (CELL_LIST_THRESHOLD, 3, True), (CELL_LIST_THRESHOLD + 1, 2, True),
    (400, 2, True), (400, 3, True), (400, 2, False), (400, 3, False),
]


def test_brute_force_cases_cover_both_searches():
    """The cases below run both searches: some at or below CELL_LIST_THRESHOLD (all pairs), the
    cell list above it in 2D and 3D, with and without a far agent (so a threshold moved past
    the cases' sizes shows up here instead of leaving the cell list untested)."""
    below = {(dim, far) for n, dim, far in BRUTE_FORCE_CASES if n <= CELL_LIST_THRESHOLD}
    above = {(dim, far) for n, dim, far in BRUTE_FORCE_CASES if n > CELL_LIST_THRESHOLD}
    assert below and above >= {(2, True), (3, True), (2, False), (3, False)}
    sizes = {n for n, _, _ in BRUTE_FORCE_CASES}
    assert {CELL_LIST_THRESHOLD, CELL_LIST_THRESHOLD + 1} <= sizes  # both sides of the switch
    lo, hi = NEAR_TIE_SIZES
    assert lo <= CELL_LIST_THRESHOLD < hi  # the near-tie test runs each search once
    assert CELL_EDGE_AGENTS > CELL_LIST_THRESHOLD  # the cell-edge test runs the cell list


@pytest.mark.parametrize(("n", "dim", "far"), BRUTE_FORCE_CASES)
def test_proximity_matches_brute_force(n, dim, far):
    """All pairs (n <= CELL_LIST_THRESHOLD) and the cell list above it against a plain sort, ties
    included; with an agent far away (the cell list hashes its cubes) and without (a dense grid)."""
    rng = np.random.default_rng(n + dim)
    pos = rng.uniform(0, 3, (2, n, dim))
    # agent 2 sees 0 and 1 at exactly the same distance, 0.25, on either side, and no one else
    # within it; far: agent 3 so far away that the bounding box is too large for a dense grid
    x = 20.0 if far else 3.5
    pos[:, :3] = x
    pos[:, 0, 0], pos[:, 1, 0] = x + 0.25, x - 0.25
    if far:
        pos[:, 3] = -1e3
    alive = rng.random((2, n)) > 0.1
    alive[:, :3] = True
    idx, dist, mask = proximity(pos, alive, 4, 0.4)
    for e in range(2):
        ref = _brute_knn(pos[e], alive[e], 4, 0.4)
        for i in range(n):
            got = [(dist[e, i, s], idx[e, i, s]) for s in range(4) if mask[e, i, s]]
            assert [g[1] for g in got] == [r[1] for r in ref[i]], (e, i)
            np.testing.assert_allclose([g[0] for g in got], [r[0] for r in ref[i]])
        assert (idx[e][~mask[e]] == 0).all() and np.isinf(dist[e][~mask[e]]).all()
    assert mask[:, 2, :2].all() and list(idx[0, 2, :2]) == [0, 1]


#: Agents in :func:`test_cell_list_keeps_neighbours_across_cell_edges` (twins included).
CELL_EDGE_AGENTS = 800


def test_cell_list_keeps_neighbours_across_cell_edges():
    """Pairs straddling a cube edge (and negative coordinates) are found."""
    r = 0.5
    half = CELL_EDGE_AGENTS // 4
    xs = np.arange(-half, half) * r - 1e-9  # just below every multiple of r (800 agents: cells)
    pos = np.stack([xs, np.zeros_like(xs)], axis=-1)
    pos = np.concatenate([pos, pos + [2e-9, 0.0]])[None]  # a twin just across each edge
    assert pos.shape[1] == CELL_EDGE_AGENTS
    alive = np.ones(pos.shape[:2], bool)
    idx, dist, mask = proximity(pos, alive, 1, r)
    n = xs.size
    np.testing.assert_array_equal(idx[0, :n, 0], np.arange(n) + n)
    np.testing.assert_allclose(dist[0, :, 0], 2e-9, atol=1e-12)


#: Agent counts of the near-tie test: one at or below the cell-list threshold, one above.
NEAR_TIE_SIZES = (30, 300)


@pytest.mark.parametrize("n", NEAR_TIE_SIZES)
def test_near_ties_go_to_the_lower_index_in_both_searches(n):
    """Distances equal up to rounding (a lattice, here 1 ulp apart) are ordered by index, so the
    lists do not depend on rounding noise; the distances reported are the true ones."""
    pos = np.full((1, n, 2), 50.0)
    pos[0, :, 0] += np.arange(n) * 10.0  # everyone far apart ...
    pos[0, 5] = [0.0, 0.0]  # ... but agent 5, with neighbours 7 at 0.1 + 1 ulp and 9 at 0.1
    pos[0, 7] = [np.nextafter(0.1, 1.0), 0.0]
    pos[0, 9] = [0.1, 0.0]
    alive = np.ones((1, n), bool)
    idx, dist, mask = proximity(pos, alive, 2, 0.5)
    assert list(idx[0, 5]) == [7, 9] and mask[0, 5].all()
    assert dist[0, 5, 0] == np.nextafter(0.1, 1.0) and dist[0, 5, 1] == 0.1
