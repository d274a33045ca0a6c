"""Ring and grid links (re-linking around dead agents) and proximity neighbours."""

import numpy as np
import pytest

from swarm_env import topology
from swarm_env.topology import grid_links, links, proximity, ring_links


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
    idx, mask = links("grid", alive, (ns, nr))
    assert not mask[0, (s + 1) * nr + r].any()  # a dead agent has no live links


def test_links_mask_self_links_when_too_few_agents():
    alive = np.array([[True, False, False]])
    _, mask = links("ring", alive, None)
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


@pytest.mark.parametrize("n", [30, 400])
def test_proximity_matches_brute_force(n, monkeypatch):
    rng = np.random.default_rng(n)
    pos = rng.uniform(0, 3, (2, n, 2))
    alive = rng.random((2, n)) > 0.1
    idx, dist, mask = proximity(pos, alive, 4, 0.4)
    for e in range(2):
        ref = _brute_knn(pos[e], alive[e], 4, 0.4)
        for i in range(n):
            got = [(dist[e, i, s], idx[e, i, s]) for s in range(4) if mask[e, i, s]]
            assert len(got) == len(ref[i])
            np.testing.assert_allclose([g[0] for g in got], [r[0] for r in ref[i]])


def test_kdtree_and_all_pairs_agree(monkeypatch):
    rng = np.random.default_rng(0)
    pos = rng.uniform(0, 2, (1, 300, 3))
    alive = np.ones((1, 300), bool)
    a = proximity(pos, alive, 5, 0.3)
    monkeypatch.setattr(topology, "KDTREE_THRESHOLD", 10_000)
    b = proximity(pos, alive, 5, 0.3)
    np.testing.assert_array_equal(a[2], b[2])
    np.testing.assert_allclose(np.where(a[2], a[1], 0), np.where(b[2], b[1], 0))
