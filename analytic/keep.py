"""Section 4, keep-in / keep-out: Algorithm 3 (space Theta) on the aligned circle.

g(psi) = (D t^2 + E t + F)/(1 + t^2) = m + r cos(psi - psi0), and Theta = {g >= Q}
(Eq. 37, Q = cos(theta)). A keep-out cone about a direction is the keep-in form about the
opposite direction (paper Eq. 5 note), which is how Eq. (21) treats the Sun.
"""

from __future__ import annotations

import numpy as np

from analytic.arcs import ArcSet
from analytic.choice import solution_space
from analytic.coefficients import sinusoid
from analytic.inputs import angles, as_float


def keepout_space(D: object, E: object, F: object, Q: object) -> ArcSet:
    """Algorithm 3: Theta = {psi : g(psi) >= Q} (rad), Q = cos(theta) in [-1, 1].

    When Theta is empty it is the maximiser [psi*, psi*] of g, the least-violating attitude
    (corrected; the printed listing returns the minimiser of |g|, see docs/errata.md).

    Examples
    --------
    g = -cos(psi) >= 1/2 on one arc through pi, 2 pi/3 <= |psi| <= pi:

    >>> from analytic import keepout_space
    >>> keepout_space(1.0, 0.0, -1.0, 0.5).to_list()
    [(2.0943951023931953, 4.188790204786391)]
    """
    D, E, F, Q = np.broadcast_arrays(*(as_float(x, n) for x, n in ((D, "D"), (E, "E"),
                                                                   (F, "F"))),
                                     angles(Q, "Q", -1.0, 1.0))
    m, r, psi0 = sinusoid(D, E, F)
    return solution_space(m, r, psi0, Q, np.full(D.shape, 2.0))
