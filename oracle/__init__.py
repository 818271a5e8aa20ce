"""Numerical truth for prioritised pointing problems: IPOPT, a convex bound and sampling.

Independent of `analytic/`: no closed forms of the paper, only the full attitude (a unit
quaternion), the requirement cosines of Eq. (1) and generic solvers.
"""

from oracle.errors import InputError
from oracle.extrema import Extrema, extrema
from oracle.lexicographic import solve
from oracle.problem import Problem, Requirement
from oracle.results import Level, Solution
from oracle.sampling import Sampling, sample

__all__ = ["Extrema", "InputError", "Level", "Problem", "Requirement", "Sampling", "Solution",
           "extrema", "sample", "solve"]
