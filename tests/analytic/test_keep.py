"""Algorithm 3: the keep-in / keep-out space Theta = {g >= Q}, against dense sampling."""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an

GRID = np.linspace(-np.pi, np.pi, 20000, endpoint=False) + 1e-5


def g_rational(D, E, F, psi):
    t = np.tan(psi / 2)
    return (D * t**2 + E * t + F) / (1 + t**2)


@pytest.mark.parametrize("D,E,F", [(0.3, -0.9, -0.5), (-0.7, 0.2, 0.1), (0.4, 0.0, 0.4),
                                   (0.2, 0.0, -0.6), (0.0, 0.5, -0.2), (0.9, 0.1, 0.8)])
def test_space_against_dense_sampling(D, E, F):
    g = g_rational(D, E, F, GRID)
    for Q in np.linspace(-1, 1, 41):
        Theta = an.keepout_space(D, E, F, Q)
        truth = g >= Q
        if truth.any():
            clear = np.abs(g - Q) > 1e-9
            assert np.array_equal(Theta.contains(GRID[None, :])[0][clear], truth[clear])
        else:  # empty: the least-violating attitude, argmax g
            pts = np.array([lo for lo, _ in Theta.to_list()])
            assert np.all(g_rational(D, E, F, pts) >= g.max() - 1e-9)


def test_theta_is_an_arc_about_the_maximum():
    D, E, F = 0.3, -0.9, -0.5
    arcs = an.keepout_space(D, E, F, 0.0).to_list()
    assert len(arcs) == 1
    mid = 0.5 * (arcs[0][0] + arcs[0][1])
    g = g_rational(D, E, F, GRID)
    assert abs(np.angle(np.exp(1j * (mid - GRID[np.argmax(g)])))) < 1e-3
