"""The lexicographic solve: level by level, IPOPT for the optimum, the convex bound as evidence.

Level k minimises the violation of requirement k over the attitudes that keep every earlier
level at its optimum. Exactness: every IPOPT answer is polished on its active set
(`oracle.polish`: Newton onto the held rows, which it then meets to rounding, and onto the
Lagrange conditions of its level), so a level's optimum v is *attained* by an attitude that
meets every held row to HOLD_SLACK = 1e-13 (cosine units), and is held for later levels at v
itself, not at v plus IPOPT's feasibility tolerance. After the last level the final attitude is
checked against every level's optimum (`Level.hold_excess`); a level it breaks by more than
HOLD_SLACK loses its certificate. Holding rules (why: exactness and IPOPT's constraint
qualifications):

- A level is held as lo - v <= c <= hi + v (v = 0: exactly), with bounds that can never bind
  (lo <= -1, hi >= 1) dropped; `hold_tol` (default 0) adds slack. A held alignment whose
  optimum is at most ZERO_TOL (c = 1, where the gradient of c vanishes) is held exactly in the
  regular form p1 . C v = 0, p2 . C v = 0, u . C v >= 0 with (p1, p2) an orthonormal pair
  perpendicular to u_B, whose gradients are independent there.
- A level with a positive optimum v (infeasible: the violation is minimised, not an error) is
  generically a single attitude. When the level is certified and its relaxation has a
  rank-one optimum at the NLP's attitude (an interior-point conic solver returns the relative
  interior of the optimal face, so rank one means a unique minimiser) every later level is
  *pinned*: evaluated at that attitude, which is then the exact lexicographic solution, and
  inherits its certificate. Two exact alignments of independent axes pin the same way. A
  rank-one Z whose second eigenvalue exceeds PIN_SPREAD may mix two close minimisers: a
  probe (IPOPT from the mirror of the NLP's attitude through Z's top eigenvector) looks for
  the second. A level with two minimisers within cert_tol is
  `ambiguous`, says so and never pins by its relaxation. On the aligned circle a level whose
  optimum is attained at the exact extremum of its cosine pins there (`circle_minimiser`):
  held by its value instead it would leave sqrt(2 e / r) of freedom for a hold excess e.
- After the solve every level's rounding gain on the aligned circle is checked
  (`oracle.rounding`): a level whose value may lie more than 1e-10 below the exact optimum
  through freedom that rounding opens above it is `ill_conditioned`, never certified; so is
  one below its bound by no more than that gain, or after a level held below its bound
  (`oracle.certify.known_to_rounding`: the bound and the value then describe sets that
  rounding alone parts, and the note gives the interval). A band held first and an alignment
  next take the closed form of `oracle.band_align`.
- On the aligned circle the held set's least value lies at one of its ends or stationary
  points (`oracle.circle`): each level evaluates them too, polished like an IPOPT answer
  ("held-set end" runs, no IPOPT), and a level no worse than the best of them is certified
  by them (`Level.certificate` "held-set ends"), whatever its bound's gap: IPOPT cannot
  follow a row flat to 3e-11 to its end, and the relaxation of a held set that is not
  connected is loose.
- The relaxation holds the NLP's attained values, never its own optima: they are no smaller
  than the true ones, so the relaxed set contains the true lexicographic set, each bound is a
  valid lower bound on the same held set, and a value below its bound by more than BOUND_TOL
  is an inconsistency (status "inconsistent"), never a certificate.

A top-priority alignment is always exactly achievable; its level is "trivial" (the smallest
rotation of [BN] that aligns, by quaternion composition) and the relaxation is restricted to
its plane of quaternions. After the last requirement the tie-break level maximises
trace([RN][BN]^T) = 4 (q . q_BN)^2 - 1, the attitude nearest the current one.

A level that one of its warm starts already meets (with every held row) costs no solve: its
optimum is zero, and zero is a lower bound of any violation ("warm start met"; half the power
levels of random campaign scenarios are met by the aligned attitude).

Multistart, one IPOPT run at a time until the bound (or the held set's ends) certifies the
best, at most starts + 2 runs per level: the warm starts (the previous level's optima, or
q_BN), the attitude recovered from a rank-one relaxation, then the deterministic
super-Fibonacci set and q_BN, or, with an alignment held, q_BN and that set interleaved with
attitudes evenly spread on its circle.

Over 500 lines: the levels, their holds, polish and certificates are one loop whose
invariants (held rows, the same held set for value and bound) must be read together.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from oracle.attitude import (
    aligned_quaternion,
    angle_between,
    attitude_distance,
    cosine_form,
    dcm_from_quaternion,
    mrp_from_quaternion,
    quaternion_from_dcm,
    super_fibonacci,
)
from oracle.band_align import least_alignment_error
from oracle.bound import MOMENT_DEGREES, BoundResult, relax_level, restrict
from oracle.certify import (
    BOUND_TOL,
    HELD_SET_END,
    HELD_SET_ENDS,
    HOLD_SLACK,
    known_to_rounding,
    verify_holds,
)
from oracle.circle import circle_points
from oracle.errors import InputError
from oracle.nlp import NLPResult, Row, solve_level
from oracle.polish import POLISH_TOL, circle_extrema, polish, project, row_excess
from oracle.problem import Problem, Requirement, rotation_matrix
from oracle.results import Level, Solution
from oracle.rounding import COSINE_ROUNDING, check_levels, sinusoid

DEFAULT_STARTS = 8
ZERO_TOL = 1e-11
"""An alignment whose optimum is at most this (1 - c) is held exactly (regular form)."""
OPTIMAL = "optimal"
"""The conic status beside which the held set's ends may certify a level."""
ZERO_ROUNDING = 4 * COSINE_ROUNDING
"""A positive optimum up to this (cosine units) cannot be told from zero (a power band whose
cosine varies by 1.3e-14 read 3.9e-15 at its extremum where the full DCM meets it): such a
level is held by its value, never pinned at the extremum of its cosine."""
DISTINCT_ANGLE = 1e-6
"""Attitudes further apart than this (rad) are distinct local optima."""
EXACT_ANGLE = 1e-12
"""A held alignment limit (rad) up to this is held exactly: rounding, not a choice."""
PIN_ANGLE = 1e-3
"""Largest angle (rad) between the relaxed and the NLP attitude for a pin."""
PIN_SPREAD = 1e-10
"""Relative second eigenvalue of the relaxed Z (plane: 1 - |y_1|) above which a rank-one Z may
mix two minimisers (theta rad apart give about theta^2 / 16, so up to ~4e-5 rad are seen as
one) and a probe looks for the second before the level may pin."""


def perpendicular_pair(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal p1, p2 with p1 . u = p2 . u = 0 (u unit)."""
    p1 = np.cross(u, np.eye(3)[int(np.argmin(np.abs(u)))])
    p1 /= np.linalg.norm(p1)
    return p1, np.cross(u, p1)


def alignment_rows(u: np.ndarray, v: np.ndarray) -> list[Row]:
    """Regular form of u . C v = 1: p1 . C v = 0, p2 . C v = 0, u . C v >= 0."""
    p1, p2 = perpendicular_pair(u)
    return [Row(cosine_form(np.outer(p1, v)), 0.0, 0.0),
            Row(cosine_form(np.outer(p2, v)), 0.0, 0.0),
            Row(cosine_form(np.outer(u, v)), 0.0, np.inf)]


def cone_rows(u: np.ndarray, v: np.ndarray, angle: float, relaxed: bool = False) -> list[Row]:
    """Angle(u, C v) <= angle, circumscribed by an octagon (regular, unlike 1 - c): the
    components of C v along four directions perpendicular to u within +-sin(angle), and
    u . C v >= 0. Holds the alignment to angle / cos(pi / 8), about 1.08 angle. relaxed: the
    last row u . C v >= cos(angle / cos(pi / 8)) instead, which every such attitude meets and
    which keeps the relaxation from mixing C v = u with C v = -u."""
    p1, p2 = perpendicular_pair(u)
    s = float(np.sin(angle))
    rows = [Row(cosine_form(np.outer(np.cos(a) * p1 + np.sin(a) * p2, v)), -s, s)
            for a in np.pi * np.arange(4) / 4]
    floor = float(np.cos(angle / np.cos(np.pi / 8))) if relaxed else 0.0
    return [*rows, Row(cosine_form(np.outer(u, v)), floor, np.inf)]


def effective_row(req: Requirement, slack: float = 0.0) -> Row:
    """lo - slack <= c <= hi + slack with bounds that cannot bind (beyond +-1) made infinite."""
    lo, hi = req.lo - slack, req.hi + slack
    return Row(req.form(), lo if lo > -1.0 else -np.inf, hi if hi < 1.0 else np.inf)


def exact_rows(req: Requirement) -> list[Row]:
    """NLP rows holding req exactly (its optimum was zero)."""
    if req.lo >= 1.0:
        return alignment_rows(req.u_B, req.v_N)
    if req.hi <= -1.0:
        return alignment_rows(req.u_B, -req.v_N)
    row = effective_row(req)
    return [row] if np.isfinite(row.lb) or np.isfinite(row.ub) else []


@dataclass
class _Run:
    q: np.ndarray
    value: float
    residual: float
    result: NLPResult

    @property
    def valid(self) -> bool:
        return self.result.success and self.residual <= HOLD_SLACK


def objective_form(q: np.ndarray, current: Row | None, T: np.ndarray | None) -> np.ndarray | None:
    """The form F whose q^T F q a level minimises near q: -T for a pure T level, +-Mc where
    the current requirement is violated above or below, None where it is met (feasibility)."""
    if current is None:
        return -T if T is not None else None
    c = q @ current.M @ q
    if c > current.ub:
        return current.M
    if c < current.lb:
        return -current.M
    return None


class _Lexicographic:
    """State of one lexicographic solve (held rows, pins) and the level procedures."""

    def __init__(self, problem: Problem, starts: int, hold_tol: float, cert_tol: float,
                 plane: bool) -> None:
        self.problem = problem
        self.q_BN = quaternion_from_dcm(problem.BN)
        self.multistart = super_fibonacci(starts) if starts else np.empty((0, 4))
        self.budget = starts + 2  # IPOPT runs a level may spend
        self.hold_tol, self.cert_tol = hold_tol, cert_tol
        reqs = problem.requirements
        self.V = restrict(np.eye(4), reqs[0].form()) if plane else np.eye(4)
        self.nlp_rows: list[Row] = []
        self.sdp_rows: list[Row] = []
        self.pin: tuple[np.ndarray, bool] | None = None
        self.pin_level: int | None = None
        self.circle_level: int | None = 0 if plane else None  # the alignment that made V a plane

    def polished(self, q: np.ndarray, value, current: Row | None, T: np.ndarray | None,
                 met_rows: list[Row]) -> np.ndarray:
        """q polished on the held rows (`oracle.polish`): the least `value` of q made feasible
        to rounding, projected onto the requirement's exact rows too, or made stationary for
        the level's objective where it is violated."""
        plane = self.V if self.V.shape[1] == 2 else None
        return polish(q, self.nlp_rows, objective_form(q, current, T), value, met_rows, plane)

    def runs(self, starts: list[np.ndarray], value, current: Row | None,
             T: np.ndarray | None, met_rows: list[Row]) -> list[_Run]:
        out = []
        for q0 in starts:
            res = solve_level(q0, self.nlp_rows, current, T)
            q = self.polished(res.q, value, current, T, met_rows) if res.success else res.q
            out.append(_Run(q, float(value(q)), row_excess(q, self.nlp_rows), res))
        return out

    def circle_runs(self, value, current: Row | None, T: np.ndarray | None,
                    met_rows: list[Row]) -> list[_Run]:
        """With the alignment held exactly, the held set's exact ends, the rows' and the
        objective's extrema and the current requirement's crossings (`oracle.circle`), each
        polished and evaluated like an IPOPT answer: starts of the oracle's own that no flat
        row hides. None off the circle."""
        if self.V.shape[1] != 2:
            return []
        forms = [F for F in (T, None if current is None else current.M) if F is not None]
        out = []
        for q0 in circle_points(self.V, self.nlp_rows, forms, current):
            # exact points already: those outside the held set are no candidates; the others
            # only projected onto the held rows (and, where that meets the requirement, onto
            # its own rows), no Newton on the objective
            if row_excess(q0, self.nlp_rows) > HOLD_SLACK:
                continue
            found = [project(q0, self.nlp_rows)]
            if met_rows:
                found.append(project(found[0], self.nlp_rows + met_rows))
            q = min(found, key=lambda x: (row_excess(x, self.nlp_rows) > HOLD_SLACK, value(x)))
            out.append(_Run(q, float(value(q)), row_excess(q, self.nlp_rows),
                            NLPResult(q, 0.0, HELD_SET_END, 0, True)))
        return out

    def best(self, runs: list[_Run]) -> _Run:
        valid = [r for r in runs if r.valid]
        if not valid:
            return min(runs, key=lambda r: (r.residual, r.value))
        low = min(r.value for r in valid)
        # Among equal optima prefer the one nearest [BN], the tie-break's choice; a zero
        # optimum only among exact zeros (a held set's end meets its row to rounding, and a
        # positive value would read as an infeasible level, held and pinned as one).
        return max((r for r in valid if r.value <= low + HOLD_SLACK
                    and (low > 0.0 or r.value == 0.0)), key=lambda r: abs(r.q @ self.q_BN))

    def already_met(self, index: int, kind: str, warm: list[np.ndarray], value,
                    met_rows: list[Row]) -> Level | None:
        """The level without a solve when a warm start, polished onto the held rows and the
        requirement's exact rows, meets the requirement exactly and every held row to
        HOLD_SLACK (the one nearest [BN] if several do): its optimum is then zero, certified
        by the trivial bound 0 (a violation is never negative). None if no warm start does."""
        polished = [self.polished(q, value, None, None, met_rows) for q in warm]
        met = [(float(value(q)), row_excess(q, self.nlp_rows), q) for q in polished]
        met = [m for m in met if m[0] == 0.0 and m[1] <= HOLD_SLACK]
        if not met:
            return None
        v, residual, q = max(met, key=lambda m: abs(m[2] @ self.q_BN))  # unit quaternions
        self.q = q
        return Level(index, kind, v, status="warm start met", residual=residual, bound=0.0,
                     gap=v, certified=True, bound_status="trivial", optima=[(v, q)])

    def optimise(self, index: int | None, kind: str, warm: list[np.ndarray], value,
                 current: Row | None, T: np.ndarray | None, offset: float,
                 met_rows: list[Row]) -> Level:
        """A level: warm starts, bound, multistart if uncertified. Relaxed value + offset is
        the bound in the level's units, on the same held rows as the IPOPT runs."""
        runs = self.runs(warm[:1], value, current, T, met_rows)
        circle = self.circle_runs(value, current, T, met_rows)
        ends = [r.value for r in circle if r.valid]
        runs += circle
        relaxed = relax_level(self.V, self.sdp_rows, current, T)
        bound = None if relaxed.value is None else max(0.0, relaxed.value + offset)

        def by_bound(run: _Run) -> bool:
            return bound is not None and -BOUND_TOL <= run.value - bound <= self.cert_tol

        def ipopt_ran() -> bool:
            return any(r.result.success for r in runs if r.result.status != HELD_SET_END)

        def at_ends(run: _Run) -> bool:
            return bool(ends) and run.value <= min(ends) + HOLD_SLACK

        def by_ends(run: _Run) -> bool:
            # the least value over the held set is at one of its ends or stationary points
            # (`oracle.circle`): a run no worse than the best of them is no worse than the
            # optimum (how much better, by rounding above, is `oracle.rounding`'s gain); only
            # beside a bound solved to optimality (value not below it), and, like any
            # certificate, after an IPOPT run that succeeded: it fails closed when either
            # solver fails
            return at_ends(run) and bound is not None and relaxed.status == OPTIMAL

        def certified(run: _Run) -> bool:
            below = bound is not None and run.value - bound < -BOUND_TOL
            return (run.valid and ipopt_ran() and not below
                    and (by_bound(run) or by_ends(run)))

        def until_certified(starts: list[np.ndarray]) -> None:
            for q0 in starts:
                if certified(self.best(runs)) or _ipopt_runs(runs) >= self.budget:
                    return
                runs.extend(self.runs([q0], value, current, T, met_rows))

        until_certified(warm[1:])
        for degree in MOMENT_DEGREES if self.V.shape[1] == 2 else ():
            if certified(self.best(runs)):
                break
            tighter = relax_level(self.V, self.sdp_rows, current, T, moments=degree)
            if tighter.value is not None and (bound is None or tighter.value + offset > bound):
                relaxed, bound = tighter, max(0.0, tighter.value + offset)
        until_certified(([relaxed.q] if relaxed.q is not None else [])
                        + self.global_starts())
        top = self.best(runs)
        if relaxed.rank == 1 and relaxed.spread > PIN_SPREAD and top.valid:
            # Z nearly rank one may mix two close minimisers: probe the mirror of the NLP's
            # attitude through Z's top eigenvector, where a second one would lie.
            mirror = 2.0 * (relaxed.q @ top.q) * relaxed.q - top.q
            runs.extend(self.runs([mirror], value, current, T, met_rows))
            top = self.best(runs)
        optima = _distinct(runs)
        ipopt = [r for r in runs if r.result.status != HELD_SET_END]
        status = top.result.status if ipopt_ran() or not ipopt else ipopt[0].result.status
        level = Level(index, kind, top.value, status=status,
                      iterations=top.result.iterations, solves=_ipopt_runs(runs),
                      residual=top.residual,
                      bound=bound, gap=None if bound is None else top.value - bound,
                      certified=certified(top), bound_status=relaxed.status, rank=relaxed.rank,
                      optima=optima)
        notes = []
        if top.valid and ipopt_ran():
            level.certificate = "bound" if by_bound(top) else HELD_SET_ENDS if at_ends(top) else ""
            if level.certified and level.certificate == HELD_SET_ENDS and level.gap is not None:
                notes.append(f"certified by the held set's ends on the circle (the bound "
                             f"leaves {level.gap:.3g} open)")
        if level.gap is not None and level.gap < -BOUND_TOL and top.valid:
            level.status = "inconsistent"
            notes.append(f"value below its own bound by {-level.gap:.3g}: inconsistent")
        near = [q for v, q in optima if v <= top.value + self.cert_tol]
        if len(near) > 1 and top.value > 0.0:  # a zero optimum's minimisers: the held set
            apart = max(attitude_distance(top.q, q) for q in near)
            level.ambiguous = True
            notes.append(f"{len(near)} minimisers within cert_tol, up to {apart:.3g} rad apart")
        elif relaxed.rank == 1 and relaxed.spread > PIN_SPREAD:
            notes.append(f"relaxation nearly rank one (spread {relaxed.spread:.3g}, two "
                         f"minimisers up to about {4 * np.sqrt(relaxed.spread):.3g} rad apart "
                         "would look so): a probe found no second one")
        level.note = "; ".join(notes)
        self.relaxed, self.q = relaxed, top.q
        return level

    def global_starts(self) -> list[np.ndarray]:
        """The super-Fibonacci set and q_BN; with an exact alignment held, q_BN and the set
        interleaved with as many aligned attitudes evenly spread on its circle (every attitude
        left lies on it, but IPOPT started exactly on it occasionally stalls: both are tried)."""
        if self.V.shape[1] != 2:
            return [*self.multistart, self.q_BN]
        half = np.pi * np.arange(len(self.multistart)) / max(len(self.multistart), 1)
        circle = [self.V @ np.array([np.cos(h), np.sin(h)]) for h in half]
        return [self.q_BN] + [q for pair in zip(circle, self.multistart, strict=True)
                              for q in pair]

    def pinned(self, index: int | None, kind: str, value) -> Level:
        q, cert = self.pin
        return Level(index, kind, float(value(q)), status="pinned", certified=cert,
                     residual=row_excess(q, self.nlp_rows), optima=[(float(value(q)), q)])

    def hold(self, req: Requirement, level: Level) -> None:
        """Hold the level at its attained optimum v for every later level: an alignment met to
        ZERO_TOL exactly (regular form, the attitude polished onto it) where the held rows
        allow it, anything else as
        lo - v - hold_tol <= c <= hi + v + hold_tol (v = 0: exactly), in the NLP and the
        relaxation alike."""
        aligned = req.lo >= 1.0 or req.hi <= -1.0
        exact = self.nlp_rows + exact_rows(req)
        q_exact = polish(self.q, exact) if aligned and level.value <= ZERO_TOL else None
        if q_exact is not None and row_excess(q_exact, exact) <= HOLD_SLACK:
            # Exact only where the held rows allow it (a power band that just misses the
            # circle leaves a positive optimum below ZERO_TOL, then held as a band).
            self.nlp_rows, self.q = exact, q_exact
            # An exact alignment (or anti-alignment) restricts Z to a plane of quaternions,
            # keeping the relaxation strictly feasible, rather than a face trace(M Z) = 1.
            sign = 1.0 if req.lo >= 1.0 else -1.0
            self.V = restrict(self.V, sign * req.form())
            if self.V.shape[1] == 2:
                self.circle_level = level.index
            if self.V.shape[1] == 1 and self.pin is None:
                # Two independent alignments leave one attitude (and IPOPT no freedom).
                self.pin, self.pin_level = (self.q, level.certified), level.index
            return
        q_extremum = self.circle_minimiser(req, level) if self.pin is None else None
        if q_extremum is not None:  # the exact minimiser: its value is the level's optimum
            level.value = min(level.value, req.violation(dcm_from_quaternion(q_extremum)))
            level.gap = None if level.bound is None else level.value - level.bound
        slack = level.value + self.hold_tol if level.value > 0.0 else 0.0
        self.nlp_rows.append(effective_row(req, slack))
        self.sdp_rows.append(effective_row(req, slack))
        if q_extremum is not None:
            self.q = q_extremum
            self.pin, self.pin_level = (q_extremum, level.certified), level.index
            if level.ambiguous:
                level.note += "; pinned at the exact extremum of its cosine on the circle"
        elif (self.pin is None and level.value > 0.0 and level.certified
                and not level.ambiguous and _pins(self.relaxed, self.q)):
            self.pin, self.pin_level = (self.q, True), level.index

    def circle_minimiser(self, req: Requirement, level: Level) -> np.ndarray | None:
        """On the aligned circle, an infeasible level's exact minimiser when it is the
        extremum of its cosine (`circle_extrema`, exact however flat the cosine, located to
        rounding / amplitude) and meets every held row to rounding: the unique minimiser
        over the whole circle, so over the held set too. None otherwise, and for a cosine
        constant to rounding (amplitude at most COSINE_ROUNDING: no unique minimiser) or an
        optimum within ZERO_ROUNDING of zero."""
        if level.value <= ZERO_ROUNDING or self.V.shape[1] != 2:
            return None  # a positive optimum within rounding of zero may be met: no pin
        F = objective_form(self.q, effective_row(req), None)
        if F is None or np.hypot(*sinusoid(self.V, F)[1:]) <= COSINE_ROUNDING:
            return None  # constant to rounding: every attitude of the circle is a minimiser
        best = None
        for x in circle_extrema(self.V, F):
            x = x / np.linalg.norm(x)
            v = req.violation(dcm_from_quaternion(x))
            # the level's best may read below the extremum by rounding alone (5.7e-15 at a
            # violation of 0.45, its polished attitude 4e-6 rad away where the violation is
            # flat to 1e-11): the extremum of a sinusoid is its least over the whole circle
            if (v <= level.value + HOLD_SLACK and row_excess(x, self.nlp_rows) <= POLISH_TOL
                    and (best is None or v < best[0])):
                best = (v, x)
        return None if best is None else best[1]


def _ipopt_runs(runs: list[_Run]) -> int:
    return sum(r.result.status != HELD_SET_END for r in runs)


def _pins(relaxed: BoundResult, q: np.ndarray) -> bool:
    return relaxed.q is not None and attitude_distance(relaxed.q, q) <= PIN_ANGLE


def _distinct(runs: list[_Run]) -> list[tuple[float, np.ndarray]]:
    kept: list[tuple[float, np.ndarray]] = []
    for r in sorted((r for r in runs if r.valid), key=lambda r: r.value):
        if all(attitude_distance(r.q, q) > DISTINCT_ANGLE for _, q in kept):
            kept.append((r.value, r.q if r.q[0] >= 0 else -r.q))
    return kept


def _closed_form(lex: _Lexicographic, level: Level, align: Requirement, band: Requirement,
                 rho: float, RN: np.ndarray) -> bool:
    """The alignment after a band, from its closed form (`oracle.band_align`): the level
    takes the exact least error rho and its unique attitude, which pins every later level,
    when that attitude meets the band and IPOPT did not beat it (else the level says it is
    inconsistent and keeps IPOPT's answer, uncertified). True when it took the closed form."""
    q = quaternion_from_dcm(RN)
    reached = min((angle_between(align.u_B, dcm_from_quaternion(x) @ align.v_N)
                   for _, x in level.optima), default=np.inf)
    if band.violation(RN) > POLISH_TOL or reached < rho - EXACT_ANGLE:
        level.certified = False
        level.note = "; ".join(x for x in (level.note, (
            f"IPOPT reached {reached:.6g} rad, the closed form {rho:.6g} rad: inconsistent"))
            if x)
        return False
    value = float(2.0 * np.sin(0.5 * rho) ** 2)
    level.value, level.bound, level.gap, level.certified = value, value, 0.0, True
    level.status, level.optima, level.ambiguous = "closed form", [(value, q)], False
    level.note = (f"least alignment error given the band, in closed form: {rho:.6g} rad "
                  f"(IPOPT reached {reached:.6g} rad); its attitude is unique")
    lex.q, lex.pin, lex.pin_level = q, (q, True), level.index
    lex.nlp_rows += cone_rows(align.u_B, align.v_N, rho)
    return True


def _check_options(starts: object, hold_tol: object, cert_tol: object) -> None:
    if not isinstance(starts, int | np.integer) or isinstance(starts, bool) or starts < 0:
        raise InputError("starts", f"must be a non-negative integer, got {starts!r}")
    for name, x in (("hold_tol", hold_tol), ("cert_tol", cert_tol)):
        if not isinstance(x, int | float) or not np.isfinite(x) or x < 0:
            raise InputError(name, f"must be a finite non-negative number, got {x!r}")


def _check_held(held: object, start_RN: object, problem: Problem) -> tuple[list[float],
                                                                          np.ndarray | None]:
    try:
        limits = [float(x) for x in held]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise InputError("held", f"expected a sequence of numbers, got {held!r}") from None
    if len(limits) > len(problem.requirements) or not all(
            np.isfinite(x) and x >= 0 for x in limits):
        raise InputError("held", "at most one finite non-negative limit per requirement, "
                         f"got {limits!r}")
    if start_RN is None:
        return limits, None
    return limits, quaternion_from_dcm(rotation_matrix(start_RN, "start_RN"))


def _hold_limit(lex: _Lexicographic, k: int, req: Requirement, limit: float) -> Level:
    """Requirement k held at a given limit (not optimised): an alignment's limit is an angle
    (rad; up to EXACT_ANGLE held exactly), any other requirement's a violation (cosine)."""
    if req.kind == "align" and limit <= EXACT_ANGLE:
        lex.nlp_rows += exact_rows(req)
        if not (k == 0 and lex.V.shape[1] == 2):
            lex.V = restrict(lex.V, req.form())
        value = 0.0
    elif req.kind == "align":
        lex.nlp_rows += cone_rows(req.u_B, req.v_N, limit)
        lex.sdp_rows += cone_rows(req.u_B, req.v_N, limit, relaxed=True)
        value = float(1.0 - np.cos(limit / np.cos(np.pi / 8)))
    else:
        lex.nlp_rows.append(effective_row(req, limit))
        lex.sdp_rows.append(effective_row(req, limit))
        value = limit
    lex.q = polish(lex.q, lex.nlp_rows)
    return Level(k, req.kind, value, status="held", certified=True,
                 note=f"held at the given limit {limit:.6g}, not optimised")


def solve(
    problem: Problem,
    *,
    starts: int = DEFAULT_STARTS,
    hold_tol: float = 0.0,
    cert_tol: float = 1e-8,
    tie_break: bool = True,
    held: Sequence[float] = (),
    start_RN: np.ndarray | None = None,
) -> Solution:
    """Lexicographic optimum of `problem` over the full attitude, with its evidence.

    starts: size of the super-Fibonacci multistart set (used only where the bound does not
    certify the warm start; a level spends at most starts + 2 IPOPT runs); hold_tol: extra
    slack added to a held positive optimum (cosine units; 0: held at the attained optimum,
    which the final attitude then meets to HOLD_SLACK); cert_tol: largest gap (cosine units)
    that certifies a level; tie_break: end with the attitude nearest [BN]; held: limits for
    the first len(held) requirements, held instead of optimised (an alignment's is an angle in
    rad, within an octagon circumscribing that cone; others a violation in cosine units), e.g.
    another solver's values, to ask what the later levels can reach given them; start_RN: a
    DCM [RN] tried first as a warm start. A failed IPOPT or conic solve is a status in the
    result, never an exception; bad input raises oracle.InputError.

    Examples
    --------
    The thrust axis +Z_B on +X_N first, then the drive axis +Y_B perpendicular to a Sun along
    +Y_N, which the aligned attitudes allow (zero incidence); both levels certified by their
    convex bounds, and the tie-break (the attitude nearest [BN]) too:

    >>> import numpy as np
    >>> from oracle import Problem, Requirement, solve
    >>> problem = Problem([Requirement.align([0, 0, 1], [1, 0, 0]),
    ...                    Requirement.power([0, 1, 0], [0, 1, 0], K=0.0)], np.eye(3))
    >>> solution = solve(problem)
    >>> solution.certified, solution.certified_levels, solution.tie_break_certified
    (True, ['0:align', '1:power'], True)
    >>> np.round(solution.RN @ [1.0, 0.0, 0.0], 9) + 0.0
    array([0., 0., 1.])
    >>> bool(abs(solution.RN[1] @ [0.0, 1.0, 0.0]) < 1e-9)
    True
    """
    if not isinstance(problem, Problem):
        raise InputError("problem", f"expected an oracle.Problem, got {type(problem).__name__}")
    _check_options(starts, hold_tol, cert_tol)
    limits, q_start = _check_held(held, start_RN, problem)
    plane = problem.aligned_first and (not limits or limits[0] <= EXACT_ANGLE)
    lex = _Lexicographic(problem, int(starts), float(hold_tol), float(cert_tol), plane)
    reqs = problem.requirements
    levels: list[Level] = []
    lex.q = q_start if q_start is not None else lex.q_BN
    warm = [lex.q_BN]
    for k, req in enumerate(reqs):
        def value(q: np.ndarray, req: Requirement = req) -> float:
            return req.violation(dcm_from_quaternion(q))

        if k < len(limits):
            levels.append(_hold_limit(lex, k, req, limits[k]))
            warm = [lex.q, lex.q_BN]
            continue
        if k == 0 and req.kind == "align":
            q = polish(aligned_quaternion(req.u_B, req.v_N, problem.BN),
                       alignment_rows(req.u_B, req.v_N))
            v = value(q)
            level = Level(0, "align", v, status="trivial", bound=0.0, gap=v,
                          certified=v <= cert_tol, optima=[(v, q)])
            lex.q = q
            # The relaxation's subspace V already holds it exactly.
            lex.nlp_rows += alignment_rows(req.u_B, req.v_N)
            levels.append(level)
            warm = [lex.q_BN, q]  # IPOPT started exactly on the circle can stall
            if q_start is not None:
                warm.insert(0, polish(q_start, lex.nlp_rows))
            continue
        if k == 0 and q_start is not None:
            warm = [q_start, lex.q_BN]
        met_rows = exact_rows(req)
        if lex.pin is not None:
            level = lex.pinned(k, req.kind, value)
        else:
            level = (lex.already_met(k, req.kind, warm, value, met_rows)
                     or lex.optimise(k, req.kind, warm, value, effective_row(req), None, 0.0,
                                     met_rows))
        if (k == 1 and req.kind == "align" and reqs[0].kind != "align" and not limits
                and levels[0].value == 0.0 and lex.pin is None):
            exact = least_alignment_error(reqs[0], req)
            if exact is not None and _closed_form(lex, level, req, reqs[0], *exact):
                levels.append(level)
                continue
        levels.append(level)
        lex.hold(req, level)
        warm = [q for v, q in level.optima if v <= level.value + cert_tol] or [lex.q]
    tie = None
    if tie_break:
        def slew(q: np.ndarray) -> float:
            return float(max(0.0, 1.0 - (q @ lex.q_BN) ** 2 / (q @ q)))

        if lex.pin is not None:
            tie = lex.pinned(None, "tie_break", slew)
        else:
            tie = lex.optimise(None, "tie_break", warm, slew, None,
                               np.outer(lex.q_BN, lex.q_BN), 1.0, [])
    q_final = lex.q / np.linalg.norm(lex.q)
    q_final = q_final if q_final[0] >= 0 else -q_final
    RN = dcm_from_quaternion(q_final)
    verify_holds(levels, reqs, RN)
    if tie is not None:
        tie.violation = float(max(0.0, 1.0 - (q_final @ lex.q_BN) ** 2))
        tie.hold_excess = tie.violation - tie.value
    if lex.V.shape[1] == 2 and lex.circle_level is not None:
        # on the circle of the alignment held exactly (first, or after a power level): every
        # other level is a row there, whose rounding may open freedom for the ones after it
        check_levels(lex.V, q_final, reqs, [lv for lv in levels if lv.index != lex.circle_level],
                     tie, lex.q_BN, lex.pin_level, lex.hold_tol)
        known_to_rounding(levels + ([tie] if tie is not None else []))
    if tie is not None and not tie.certified and not tie.note:
        tie.note = "tie-break uncertified: the nearest attitude is not proven"
    held = [angle_between(r.u_B, RN @ r.v_N) for r, lv in zip(reqs, levels, strict=True)
            if r.kind == "align" and lv.value <= ZERO_TOL]
    last = tie if tie is not None else levels[-1]
    return Solution(levels, tie, RN, mrp_from_quaternion(q_final), q_final,
                    problem.violations(RN), all(lv.certified for lv in levels),
                    max(held) if held else None, [q for _, q in last.optima])
