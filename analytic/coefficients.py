"""Requirements on the circle of aligned attitudes: paper Eqs. (12), (13), (20), (21), (1).

For any requirement of the form of Eq. (1), `c(psi) = u_B . RN(psi) v_N` with
`RN(psi) = PRV(h1_B, psi) DN` is exactly `c = m + p cos(psi) + q sin(psi)` with
`m = (u.h)(v.h)`, `p = u.v - m`, `q = h.(u x v)` (`v = DN v_N`, `h = h1_B`), and with
`t = tan(psi/2)`, `c = (A t^2 + B t + C)/(1 + t^2)` where `A = m - p`, `B = 2 q`, `C = m + p`.
The sinusoid `c = m + r cos(psi - psi0)`, `r = hypot(p, q)`, `psi0 = atan2(q, p)`, has no
singular case (A = 0, B = 0, t infinite at psi = pi).
"""

from __future__ import annotations

import numpy as np

from analytic import kernels
from analytic.vectors import cross, dot, matvec


def circle_coefficients(
    u_B: np.ndarray, v_N: np.ndarray, h1_B: np.ndarray, DN: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m, p, q) of `u_B . RN(psi) v_N = m + p cos(psi) + q sin(psi)` (general Eq. 1 form)."""
    v_D = matvec(DN, v_N)
    uh = dot(u_B, h1_B)
    vh = dot(v_D, h1_B)
    m = uh * vh
    return m, dot(u_B, v_D) - m, dot(h1_B, cross(u_B, v_D))


def power_coefficients(
    a_B: np.ndarray, s_D: np.ndarray, e_B: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A, B, C of paper Eq. (13): drive axis a_B, Sun s_D in frame D, rotation axis e_B = h1_B."""
    se, ae = dot(s_D, e_B), dot(a_B, e_B)
    sa = dot(s_D, a_B)
    return 2.0 * se * ae - sa, 2.0 * dot(a_B, cross(s_D, e_B)), sa


def keepout_coefficients(
    h2_B: np.ndarray, s_D: np.ndarray, e_B: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """D, E, F of paper Eq. (21): panel normal h2_B kept off the Sun s_D (cone axis -s)."""
    sh = dot(s_D, h2_B)
    return sh - 2.0 * dot(s_D, e_B) * dot(h2_B, e_B), 2.0 * dot(h2_B, cross(e_B, s_D)), -sh


def quadratic_form(
    m: np.ndarray, p: np.ndarray, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of the t = tan(psi/2) form (Eqs. 12, 20) from the sinusoid (m, p, q)."""
    return m - p, 2.0 * q, m + p


def sinusoid(
    A: np.ndarray, B: np.ndarray, C: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(m, r, psi0) with (A t^2 + B t + C)/(1 + t^2) = m + r cos(psi - psi0), t = tan(psi/2).

    m = (A + C)/2, r = sqrt((A - C)^2 + B^2)/2 >= 0, psi0 = atan2(B, C - A) (rad).
    """
    A, B, C = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64) for x in (A, B, C)))
    flat = [np.ascontiguousarray(x).reshape(-1) for x in (A, B, C)]
    out = np.empty((3, flat[0].size))
    kernels.sinusoid(*flat, *out)  # compiled, in parallel: numpy took three passes and temporaries
    return tuple(x.reshape(A.shape) for x in out)
