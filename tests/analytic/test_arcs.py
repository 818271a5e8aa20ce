"""ArcSet: unions of closed arcs with wrap-around, checked against dense sampling."""

from __future__ import annotations

import numpy as np
import pytest

from analytic.arcs import ArcSet, band, wrap

GRID = np.linspace(-np.pi, np.pi, 4001, endpoint=False) + 1e-4


def _random_sets(rng, n, j):
    lo = rng.uniform(-4, 4, (n, j))
    length = rng.choice([0.0, 0.3, 1.5, 3.0, 5.0, 7.0], (n, j)) * rng.uniform(0.5, 1, (n, j))
    valid = rng.random((n, j)) < 0.8
    return ArcSet.from_arcs(lo, length, valid), (lo, length, valid)


def _truth(params, psi):
    lo, length, valid = params
    d = np.mod(psi[None, None, :] - lo[..., None], 2 * np.pi)
    inside = (d <= np.minimum(length, 2 * np.pi)[..., None]) & valid[..., None]
    return inside.any(axis=1)


def test_membership_union_intersection_measure_by_sampling(rng):
    S1, p1 = _random_sets(rng, 300, 2)
    S2, p2 = _random_sets(rng, 300, 3)
    g = np.broadcast_to(GRID, (300, GRID.size))
    t1, t2 = _truth(p1, GRID), _truth(p2, GRID)
    assert np.array_equal(S1.contains(g), t1)
    assert np.array_equal(S1.union(S2).contains(g), t1 | t2)
    inter = S1.intersection(S2)
    assert np.array_equal(inter.contains(g), t1 & t2)
    np.testing.assert_allclose(inter.measure(), (t1 & t2).mean(1) * 2 * np.pi, atol=0.01)
    np.testing.assert_allclose(S1.measure(), t1.mean(1) * 2 * np.pi, atol=0.01)


def test_distance_and_nearest_by_sampling(rng):
    S, p = _random_sets(rng, 200, 2)
    fine = np.linspace(-np.pi, np.pi, 20001)
    inside = _truth(p, fine)
    x = rng.uniform(-np.pi, np.pi, 200)
    d = S.distance(x[:, None])[:, 0]
    near = S.nearest(x)
    for k in range(200):
        if S.is_empty()[k]:
            assert np.isinf(d[k]) and not inside[k].any()
            continue
        lo, length, valid = (q[k] for q in p)
        ends = np.concatenate([lo[valid], (lo + length)[valid]])  # isolated points included
        dist = np.abs(wrap(np.concatenate([fine[inside[k]], ends]) - x[k]))
        assert abs(d[k] - dist.min()) < 1e-3
        assert abs(abs(wrap(near[k] - x[k])) - d[k]) < 1e-12
    assert np.all(S.contains(near[:, None])[~S.is_empty(), 0])


def test_wraparound_arc_reported_as_one():
    S = ArcSet.from_arcs(np.array([3.0]), np.array([1.0]), np.array([True]))
    assert S.to_list() == [(3.0, 4.0)]
    lo, length, valid = S.arcs()
    assert valid.sum() == 1 and lo[0] == 3.0 and length[0] == pytest.approx(1.0)
    full = ArcSet.circle(())
    assert full.to_list() == [(-np.pi, np.pi)]
    assert full.measure() == pytest.approx(2 * np.pi)
    pt = ArcSet.points(np.array([np.pi]))
    assert pt.to_list() == [(-np.pi, -np.pi)]
    assert pt.measure() == 0 and not pt.is_empty()


@pytest.mark.parametrize("m,r", [(0.0, 1.0), (0.3, 0.5), (-0.2, 0.7), (0.5, 0.0), (0.0, 1e-18)])
def test_band_against_sampling(rng, m, r):
    psi0 = rng.uniform(-np.pi, np.pi, 50)
    lo = rng.uniform(-1.2, 0.8, 50)
    hi = lo + rng.uniform(0, 1.5, 50)
    S = band(m, r, psi0, lo, hi)
    c = m + r * np.cos(GRID[None, :] - psi0[:, None])
    truth = (lo[:, None] <= c) & (c <= hi[:, None])
    clear = (np.abs(c - lo[:, None]) > 1e-9) & (np.abs(c - hi[:, None]) > 1e-9)
    got = S.contains(np.broadcast_to(GRID, c.shape))
    assert np.array_equal(got[clear], truth[clear])
    assert S.arcs()[2].sum(-1).max() <= 2


def test_band_with_tiny_amplitude_raises_no_warning():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        S = band(np.array([0.5, -0.3]), np.array([1e-310, 5e-324]), np.zeros(2),
                 np.array([-0.1, -0.1]), np.array([0.1, 0.1]))
    # m outside [lo, hi] with r ~ 0: empty; the sinusoid cannot reach the band.
    assert np.all(S.is_empty())
