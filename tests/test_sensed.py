"""Topology ``sensed``: the ring's slots re-formed every step from what each agent senses
(:mod:`swarm_env.parts.sensed`), on constructed configurations and in the world."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.policies import make_policy
from swarm_env import World, make_config
from swarm_env.faults import MessageBuffer
from swarm_env.parts import SensedRing


def _two_loops(gap: float, n: int = 12, phase: float = 0.1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Two unit circles side by side, ``gap`` apart, ``n`` agents each; the gradient of a bump on
    each (pointing to its own centre), and which loop each agent is on."""
    pts, grads, loop = [], [], []
    for k, cx in enumerate((-1.0 - gap / 2, 1.0 + gap / 2)):
        a = np.linspace(0.0, 2 * np.pi, n, endpoint=False) + phase * (k + 1)
        p = np.stack([cx + np.cos(a), np.sin(a)], axis=-1)
        pts.append(p)
        grads.append(np.array([cx, 0.0]) - p)
        loop += [k] * n
    return np.concatenate(pts)[None], np.concatenate(grads)[None], np.array(loop)


@pytest.mark.parametrize("gap", [0.05, 0.15, 0.4])
@pytest.mark.parametrize("phase", [0.0, 0.13, 0.26])
def test_links_stay_on_their_own_loop(gap: float, phase: float) -> None:
    pos, grad, loop = _two_loops(gap, phase=phase)
    n = pos.shape[1]
    alive = np.ones((1, n), dtype=bool)
    idx, mask = SensedRing().sensed_links(pos, alive, grad)
    assert mask.all(), "every agent has four links on a loop of 12"
    assert (loop[idx[0]] == loop[:, None]).all(), "a link crossed to the other loop"
    # and they are the ring of each loop, in its slots: along perp(grad C) (clockwise here) the
    # next agent is the one before in angle order
    per = 12
    for i in range(n):
        base, k = (i // per) * per, i % per
        ring = [base + (k + s) % per for s in (2, 1, -1, -2)]  # i-2, i-1, i+1, i+2 along the tangent
        assert idx[0, i].tolist() == ring, (i, idx[0, i].tolist(), ring)
    # the configuration has teeth: near the gap an agent's nearest other agent is on the other loop
    if gap < 0.3:
        d = np.linalg.norm(pos[0, :, None] - pos[0, None], axis=-1) + np.eye(n) * 1e9
        assert (loop[d.argmin(axis=1)] != loop).any()


def test_second_nearest_ahead_would_cross_but_two_hops_do_not() -> None:
    """Where the tops of both loops travel the same way, the second-nearest agent ahead can be on
    the other loop; the two-hop link goes through the one-hop neighbour instead."""
    pos, grad, loop = _two_loops(0.15, phase=0.1)
    n = pos.shape[1]
    rel = pos[0, None] - pos[0, :, None]
    tau = np.stack([-grad[0, :, 1], grad[0, :, 0]], -1)  # perp(grad C) = (-g_y, g_x)
    tau /= np.linalg.norm(tau, axis=-1, keepdims=True)
    along = np.einsum("ijd,id->ij", rel, tau)
    same = tau @ tau.T > 0
    d = np.where((along > 0) & same & ~np.eye(n, dtype=bool), np.linalg.norm(rel, axis=-1), np.inf)
    second = np.argsort(d, axis=1)[:, 1]
    assert (loop[second] != loop).any(), "the construction should trip the second-nearest rule"
    idx, _ = SensedRing().sensed_links(pos, np.ones((1, n), dtype=bool), grad)
    assert (loop[idx[0, :, 3]] == loop).all()


def test_no_gradient_no_links_and_dead_or_unheard_agents_are_not_linked() -> None:
    pos, grad, _ = _two_loops(0.3)
    n = pos.shape[1]
    alive = np.ones((1, n), dtype=bool)
    grad = grad.copy()
    grad[0, 0] = 0.0
    alive[0, 5] = False
    idx, mask = SensedRing().sensed_links(pos, alive, grad)
    assert not mask[0, 0].any() and not mask[0, 5].any()
    assert not (mask[0] & (idx[0] == 0)).any() and not (mask[0] & (idx[0] == 5)).any()
    assert (idx[0, ~mask[0]] == np.nonzero(~mask[0])[0]).all(), "a masked slot points at the agent itself"
    # a hearing range below two hops (chord 1.0 on 12 agents of radius 1) keeps one hop only
    idx, mask = SensedRing(link_radius=0.7).sensed_links(pos, np.ones((1, n), dtype=bool), _two_loops(0.3)[1])
    assert mask[0, :, 1:3].all() and not mask[0, :, [0, 3]].any()


def test_the_ends_of_a_chain_link_across_a_wide_gap() -> None:
    """Agents over two thirds of a circle (a gap of 120 degrees, as failures can leave): the two
    ends travel ways more than a right angle apart, and having nobody else on that side they link
    to each other, closing the ring."""
    n = 10
    a = np.linspace(0.0, 4 * np.pi / 3, n)
    pos = np.stack([np.cos(a), np.sin(a)], axis=-1)[None]
    idx, mask = SensedRing().sensed_links(pos, np.ones((1, n), dtype=bool), -pos)
    assert mask.all()
    # clockwise travel: agent 0 (angle 0) has nobody ahead on its way but agent n-1 across the gap
    assert idx[0, 0, 2] == n - 1 and idx[0, n - 1, 1] == 0
    assert idx[0, 0].tolist() == [2, 1, n - 1, n - 2]


def test_fixed_links_are_refused() -> None:
    with pytest.raises(TypeError, match="sensed_links"):
        SensedRing().links(np.ones((1, 4), dtype=bool))


def test_world_reforms_links_from_the_sensed_gradient_every_step() -> None:
    """After every step (and at reset) the world's links are sensed_links of the new positions
    and the sensed gradient, on both schedules, and the observation's link blocks follow them."""
    for fused in (True, False):
        w = World(make_config("paper_2d_swarm", topology="sensed", noise_grad=0.05), 2)
        w.fused = fused
        w.reset(seed=3)
        rng = np.random.default_rng(0)
        changed = 0
        for _ in range(30):
            before = w.sensing.link_idx.copy()
            w.step(rng.normal(0.0, 2.0, w.positions.shape))
            s = w.sensing
            idx, mask = w.config.topology.sensed_links(w.positions, w.alive, s.sensed_grad_c)
            np.testing.assert_array_equal(s.link_idx, idx)
            np.testing.assert_array_equal(s.link_mask, mask)
            obs = w.observe()
            rel = obs[..., w.layout["link_rel"]].reshape(idx.shape + (2,))
            expect = w.positions[np.arange(2)[:, None, None], idx] - w.positions[:, :, None]
            np.testing.assert_allclose(rel, np.where(mask[..., None], expect, 0.0), atol=1e-6)
            changed += int((before != s.link_idx).any())
        assert changed > 10, "random steps should re-form the links"


def test_message_buffer_follows_a_source_to_its_new_slot() -> None:
    pos5 = np.array([[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]]])
    c = np.arange(5.0)[None]
    big = np.zeros((1, 5, 4), dtype=np.int64)
    big[0, 0] = [1, 2, 3, 4]
    bigmask = np.zeros((1, 5, 4), dtype=bool)
    bigmask[0, 0] = True
    buf = MessageBuffer((1, 5, 4), 2, loss=1.0)  # every message lost unless refreshed
    rng = np.random.default_rng(0)
    buf.update(rng, pos5, big, bigmask, c, np.array([True]))
    np.testing.assert_array_equal(buf.c[0, 0], [1, 2, 3, 4])
    moved = big.copy()
    moved[0, 0] = [2, 1, 0, 4]  # 1 and 2 swap slots, 3 leaves for agent 0 (itself: masked), 4 stays
    moved_mask = bigmask.copy()
    moved_mask[0, 0, 2] = False
    c2 = c + 10.0
    buf.follow_sources(moved, moved_mask)
    buf.update(rng, pos5, moved, moved_mask, c2, np.array([False]))
    np.testing.assert_array_equal(buf.c[0, 0], [2, 1, 0, 4])  # old messages kept, moved with their sources
    np.testing.assert_array_equal(buf.age[0, 0], [1, 1, 0, 1])
    # without following, a swapped source would be refreshed at once (the fixed ring's rule)
    buf2 = MessageBuffer((1, 5, 4), 2, loss=1.0)
    buf2.update(rng, pos5, big, bigmask, c, np.array([True]))
    buf2.update(rng, pos5, moved, moved_mask, c2, np.array([False]))
    np.testing.assert_array_equal(buf2.c[0, 0, :2], [12, 11])


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_2d_time_varying", "split_merge_2d", "gyre_2d"])
def test_the_snake_runs_on_sensed_links(scenario: str) -> None:
    w = World(make_config(scenario, topology="sensed"), 2)
    policy = make_policy("snake", w)
    w.reset(seed=0)
    for _ in range(60):
        w.step(policy.act_batch(w.observe()))
    assert np.isfinite(w.positions).all()
    assert w.sensing.link_mask[w.alive].any()
    assert np.isfinite(w.metrics()["mean_relative_error"]).all()


def test_paper_harness_measures_what_its_table_says() -> None:
    """baselines.beyond's paper-scenario figures against a record run here (not its own strings),
    for both topologies; failures count as lost, not as off."""
    from baselines import beyond
    from swarm_env import episodes

    for topology in ("ring", "sensed"):
        result = beyond.run_paper("paper_2d_swarm_failures", topology, steps=350)
        w = World(make_config("paper_2d_swarm_failures", topology=topology))
        rec = episodes.run_episodes(w, make_policy("snake", w), seed=0, steps=350)
        late = rec.t[:, 0] >= beyond.SETTLE
        err = np.where(rec.alive[:, 0], rec.relative_error[:, 0], np.nan)[late]
        assert result.topology == topology
        assert result.mean_error == pytest.approx(np.nanmean(np.nanmean(err, axis=1)))
        assert result.worst_error == pytest.approx(np.nanmax(err))
        assert result.lost == 5 and result.n_agents == 25  # agents 10 to 14 fail at t = 3
        assert result.mean_coverage == pytest.approx(rec.metrics["coverage"][late, 0].mean())
        text = beyond.paper_table([result])
        assert f"| {topology} | {100 * result.mean_error:.2f}% |" in text and "of 20 | 5 |" in text
