"""analytic.reference: lexicographic optimality against dense sampling of the aligned circle."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import analytic as an
from analytic import kernels
from analytic.alignment import vector_angle
from analytic.choice import closest_to
from analytic.coefficients import sinusoid
from analytic.reference import _single_inputs
from conftest import prv_scipy, random_dcms, random_units

GRID = np.linspace(-np.pi, np.pi, 40000, endpoint=False)
NOT_WORSE, BETTER = 1e-12, 1e-6


def _scenarios(rng, n, kinds):
    BN = random_dcms(rng, n)
    reqs = []
    for kind in kinds:
        u, v = random_units(rng, n), random_units(rng, n)
        if kind == "align":
            reqs.append(an.Align(u, v))
        elif kind == "power":
            K = np.where(rng.random(n) < 0.4, 0.0, rng.uniform(0, 0.6, n))
            reqs.append(an.Power(u, v, K))
        elif kind == "keep_in":
            reqs.append(an.KeepIn(u, v, rng.uniform(0.1, 2.0, n)))
        else:
            reqs.append(an.KeepOut(u, v, rng.uniform(0.3, 2.5, n)))
    return BN, reqs


def _vec(x, k):
    """Unit vector of scenario k."""
    v = np.asarray(x, float)[k]
    return v / np.linalg.norm(v)


def _sampled_violations(ref, reqs, k):
    """Violation vectors (M, n) on the dense circle through ref.DN, built with scipy."""
    h1 = _vec(reqs[0].u_B, k)
    RN = prv_scipy(np.broadcast_to(h1, (*GRID.shape, 3)), GRID) @ ref.DN[k]
    out = []
    for req in reqs:
        u = _vec(req.u_B, k)
        v = _vec(req.v_N, k)
        c = np.einsum("i,mij,j->m", u, RN, v)
        if req.kind == "align":
            out.append(np.maximum(0, 1 - c))
        elif req.kind == "power":
            out.append(np.maximum(0, np.abs(c) - np.asarray(req.K)[k]))
        elif req.kind == "keep_in":
            out.append(np.maximum(0, np.cos(np.asarray(req.theta)[k]) - c))
        else:
            out.append(np.maximum(0, c - np.cos(np.asarray(req.theta)[k])))
    return np.stack(out, -1)


def _beaten(v_ref, samples):
    """Mask of samples lexicographically better than v_ref (not worse, then clearly better)."""
    beaten = np.zeros(len(samples), bool)
    still = np.ones(len(samples), bool)
    for lvl in range(samples.shape[1]):
        beaten |= still & (samples[:, lvl] < v_ref[lvl] - BETTER)
        still &= samples[:, lvl] <= v_ref[lvl] + NOT_WORSE
    return beaten


@pytest.mark.parametrize("kinds", [("align", "power", "keep_out"), ("align", "keep_out", "power"),
                                   ("align", "power", "keep_in", "keep_out"),
                                   ("align", "keep_in", "keep_out", "keep_out")])
def test_no_sample_of_the_circle_beats_the_reference(rng, kinds):
    n = 150
    BN, reqs = _scenarios(rng, n, kinds)
    ref = an.reference(BN, reqs)
    assert np.all(ref.alignment_error <= 1e-12)
    for k in range(n):
        samples = _sampled_violations(ref, reqs, k)
        assert not _beaten(ref.violation[k], samples).any(), (kinds, k, ref.violation[k])
        # the reported violations are those of the attitude returned
        RN = prv_scipy(_vec(reqs[0].u_B, k),
                       ref.psi[k]) @ ref.DN[k]
        np.testing.assert_allclose(RN, ref.RN[k], atol=1e-13)


def test_spaces_are_nested_and_hold_where_no_conflict(rng):
    BN, reqs = _scenarios(rng, 400, ("align", "power", "keep_out", "keep_in"))
    ref = an.reference(BN, reqs)
    for j in range(1, len(ref.spaces)):
        outer, inner = ref.spaces[j - 1], ref.spaces[j]
        ends = np.concatenate([inner.start, inner.stop], -1)
        ok = np.concatenate([inner.valid, inner.valid], -1)
        assert np.all(outer.contains(ends)[ok])
    clean = ~ref.conflict.any(-1)
    assert np.all(ref.holds[clean])
    assert np.all(ref.spaces[-1].contains(ref.psi[:, None])[:, 0])


def test_paper_choice_between_the_two_solutions_agrees(rng):
    """Section 3: K = 0 with Delta > 0 gives two solutions; the paper keeps the one that
    satisfies the keep-out requirement, else the one with the larger g."""
    n = 400
    BN, reqs = _scenarios(rng, n, ("align", "power", "keep_out"))
    reqs[1] = an.Power(reqs[1].u_B, reqs[1].v_N, 0.0)
    ref = an.reference(BN, reqs)
    two = ref.case[:, 1] == an.Case.TWO_POINTS
    assert two.sum() > 100
    checked = 0
    for k in np.flatnonzero(two):
        pts = [lo for lo, _ in ref.spaces[0].to_list(k)]
        h1 = _vec(reqs[0].u_B, k)
        u = _vec(reqs[2].u_B, k)
        v = _vec(reqs[2].v_N, k)
        g = [-u @ prv_scipy(h1, p) @ ref.DN[k] @ v for p in pts]  # cone axis -s, as Eq. (20)
        Q = -np.cos(np.asarray(reqs[2].theta)[k])
        ok = [gi >= Q - 1e-12 for gi in g]
        if all(ok):  # both satisfy: the documented rule is the one nearest the attitude
            continue
        choice = pts[ok.index(True)] if any(ok) else pts[int(np.argmax(g))]
        assert abs(np.angle(np.exp(1j * (choice - ref.psi[k])))) < 1e-9
        checked += 1
    assert checked > 50


def test_tie_break_is_the_nearest_feasible_attitude(rng):
    n = 200
    BN, reqs = _scenarios(rng, n, ("align", "keep_in"))
    reqs[1] = an.KeepIn(reqs[1].u_B, reqs[1].v_N, np.full(n, 1.2))
    ref = an.reference(BN, reqs)
    for k in range(n):
        h1 = _vec(reqs[0].u_B, k)
        RN = prv_scipy(np.broadcast_to(h1, (*GRID.shape, 3)), GRID) @ ref.DN[k]
        samples = _sampled_violations(ref, reqs, k)
        feas = samples[:, 1] <= ref.violation[k, 1] + 1e-12
        tr = np.einsum("mij,ij->m", RN, BN[k])
        assert np.trace(ref.RN[k] @ BN[k].T) >= tr[feas].max(initial=-np.inf) - 1e-9


def test_whole_circle_feasible_returns_the_current_attitude_when_aligned(rng):
    BN = random_dcms(rng, 20)
    h1_B = random_units(rng, 20)
    hR1_N = np.einsum("nji,nj->ni", BN, h1_B)
    ref = an.reference(BN, [an.Align(h1_B, hR1_N), an.KeepIn(h1_B, hR1_N, 0.5)])
    np.testing.assert_allclose(ref.RN, BN, atol=1e-14)
    np.testing.assert_allclose(ref.sigma_RN, an.frames.dcm_to_mrp(BN), atol=1e-13)


def test_power_first_relaxes_the_alignment_by_the_eq23_gap(rng):
    n = 300
    BN, reqs = _scenarios(rng, n, ("power", "align", "keep_out"))
    K = rng.uniform(0, 0.3, n)
    reqs[0] = an.Power(reqs[0].u_B, reqs[0].v_N, K)
    ref = an.reference(BN, reqs)
    a, s, h1, hR1 = reqs[0].u_B, reqs[0].v_N, reqs[1].u_B, reqs[1].v_N  # unit already
    gap = np.maximum(an.best_incidence(vector_angle(a, h1), vector_angle(s, hR1))
                     - np.arcsin(K), 0.0)
    assert np.all(ref.violation[:, 0] <= 1e-12)  # power holds
    np.testing.assert_allclose(ref.alignment_error, gap, atol=1e-9)
    relaxed = ref.case[:, 1] == an.Case.ALIGN_RELAXED
    assert relaxed.sum() > 20 and np.all(gap[~relaxed] <= 1e-12)
    # no random attitude that holds power aligns better (sampled lower-bound check)
    for k in np.flatnonzero(relaxed)[:20]:
        R = random_dcms(rng, 200000)
        ok = np.abs(np.einsum("i,mij,j->m", a[k], R, s[k])) <= K[k]
        err = vector_angle(np.einsum("mji,j->mi", R[ok], h1[k]), hR1[k])
        assert err.min() >= gap[k] - 1e-9


def test_power_first_equals_alignment_first_when_achievable(rng):
    n = 200
    BN, reqs = _scenarios(rng, n, ("power", "align", "keep_out"))
    reqs[0] = an.Power(reqs[0].u_B, reqs[0].v_N, np.full(n, 0.9))
    first = an.reference(BN, reqs)
    second = an.reference(BN, [reqs[1], reqs[0], reqs[2]])
    same = first.case[:, 1] == an.Case.ALIGNED
    assert same.sum() > 150
    np.testing.assert_allclose(first.RN[same], second.RN[same], atol=1e-13)


def test_batch_shapes_broadcast(rng):
    BN = random_dcms(rng, 6).reshape(2, 3, 3, 3)
    ref = an.reference(BN, [an.Align([0, 0, 1], [1, 0, 0]),
                            an.Power([0, 1, 0], [0.6, 0.8, 0], np.zeros((2, 1)))])
    assert ref.RN.shape == (2, 3, 3, 3) and ref.violation.shape == (2, 3, 2)
    assert ref.spaces[0].shape == (2, 3)
    single = an.reference(np.eye(3), [an.Align([0, 0, 1], [1, 0, 0])])
    assert single.RN.shape == (3, 3) and single.spaces == ()


def test_unsupported_orders_raise():
    with pytest.raises(an.InputError) as e:
        an.reference(np.eye(3), [an.Power([0, 1, 0], [1, 0, 0]), an.KeepOut([1, 0, 0],
                                                                             [1, 0, 0], 0.5)])
    assert e.value.field == "requirements"
    with pytest.raises(an.InputError):
        an.reference(np.eye(3), [an.KeepOut([1, 0, 0], [1, 0, 0], 0.5),
                                 an.Align([0, 0, 1], [1, 0, 0])])
    with pytest.raises(an.InputError):
        an.reference(np.eye(3), [an.Align([0, 0, 1], [1, 0, 0]), an.Align([0, 1, 0], [1, 0, 0])])


def test_eq38_closest_point_is_the_lexicographic_choice(rng):
    """Psi (power) and Theta (keep-out) disjoint: Eq. (38) picks the largest g over Psi."""
    A, B, C, D, E, F = rng.uniform(-1, 1, (6, 3000))
    K, Q = rng.uniform(0, 0.3, 3000), rng.uniform(0.2, 1.0, 3000)
    Psi, Theta = an.power_space(A, B, C, K), an.keepout_space(D, E, F, Q)
    disjoint = Psi.intersection(Theta).is_empty() & ~Theta.is_empty()
    assert disjoint.sum() > 200
    psi = closest_to(Psi, Theta)
    m, r, psi0 = sinusoid(D, E, F)
    g = m + r * np.cos(psi - psi0)
    for k in np.flatnonzero(disjoint)[:300]:
        best = -np.inf
        for lo, hi in Psi.to_list(k):  # sample Psi densely
            x = np.linspace(lo, hi, 2001)
            best = max(best, (m[k] + r[k] * np.cos(x - psi0[k])).max())
        assert g[k] >= best - 1e-9


def test_case_codes_match_sampling(rng):
    n = 600
    BN, reqs = _scenarios(rng, n, ("align", "power"))
    reqs[1] = an.Power(reqs[1].u_B, reqs[1].v_N, rng.choice([0.0, 0.2, 0.6, 0.95], n))
    ref = an.reference(BN, reqs)
    seen = set()
    for k in range(n):
        f = _sampled_violations(ref, reqs, k)[:, 1]
        case = an.Case(ref.case[k, 1])
        seen.add(case)
        inside = f == 0
        runs = np.count_nonzero(inside != np.roll(inside, 1)) // 2
        if case == an.Case.CIRCLE:
            assert inside.all()
        elif case == an.Case.EMPTY:
            assert not inside.any() and ref.conflict[k, 1]
        elif case == an.Case.ONE_ARC:
            assert runs == 1 and not inside.all()
        elif case == an.Case.TWO_ARCS:
            assert runs == 2
        elif case == an.Case.TWO_POINTS:
            assert float(reqs[1].K[k]) == 0.0
    assert {an.Case.CIRCLE, an.Case.EMPTY, an.Case.ONE_ARC, an.Case.TWO_ARCS,
            an.Case.TWO_POINTS} <= seen


def test_degenerate_geometry_is_finite_and_optimal(rng):
    """Axes along each other (r = 0), cones of 0 and pi, K at the critical values, exact
    anti-parallel alignment: every output finite and no sample of the circle beats it."""
    ax = np.eye(3)
    cases = []
    for h1, hR1, a, s in [(ax[2], ax[2], ax[2], ax[0]), (ax[2], -ax[2], ax[0], ax[2]),
                          (ax[0], ax[0], ax[0], ax[0]), (ax[1], -ax[1], ax[0], ax[1]),
                          (ax[2], ax[2], ax[0], ax[1]), (ax[0], ax[1], ax[1], ax[0])]:
        for K in (0.0, 0.5, 1.0):
            for theta in (0.0, np.pi / 2, np.pi):
                cases.append((h1, hR1, a, s, K, theta))
    n = len(cases)
    h1, hR1, a, s = (np.array([c[i] for c in cases]) for i in range(4))
    K = np.array([c[4] for c in cases])
    theta = np.array([c[5] for c in cases])
    BN = random_dcms(rng, n)
    reqs = [an.Align(h1, hR1), an.Power(a, s, K), an.KeepOut(a, hR1, theta)]
    ref = an.reference(BN, reqs, an.ArrayGeometry(np.cross(a, rng.normal(size=(n, 3))), 0.3,
                                                   0.4))
    for field in ("RN", "psi", "cosine", "violation", "gamma", "alpha", "epsilon"):
        assert np.all(np.isfinite(getattr(ref, field))), field
    assert np.all(ref.alignment_error <= 1e-12)
    for k in range(n):
        assert not _beaten(ref.violation[k], _sampled_violations(ref, reqs, k)).any(), k


@pytest.mark.parametrize("tilt", [0.0, 1e-15, 1e-13])
def test_requirement_constant_to_rounding_leaves_the_tie_break_to_the_attitude(rng, tilt):
    """a (nearly) along h1: the power cosine is the same on the whole circle to < 1e-12, so
    the reference is the aligned attitude nearest BN (psi = 0), not an argmin of rounding."""
    n = 50
    BN = random_dcms(rng, n)
    h1, hR1, s = random_units(rng, n), random_units(rng, n), random_units(rng, n)
    w = np.cross(h1, rng.normal(size=(n, 3)))
    a = h1 + tilt * w / np.linalg.norm(w, axis=1, keepdims=True)
    ref = an.reference(BN, [an.Align(h1, hR1), an.Power(a, s, 0.0)])
    np.testing.assert_allclose(ref.psi, 0.0, atol=1e-12)
    np.testing.assert_allclose(ref.RN, ref.DN, atol=1e-12)


def test_power_identically_zero_to_rounding_keeps_the_whole_circle(rng):
    """a perpendicular to h1 and the Sun on hR1: f = 0 on the whole circle (up to rounding),
    so with K = 0 every aligned attitude holds and the nearest one (psi = 0) is the answer."""
    n = 50
    BN = random_dcms(rng, n)
    h1, hR1 = random_units(rng, n), random_units(rng, n)
    a = np.cross(h1, rng.normal(size=(n, 3)))
    ref = an.reference(BN, [an.Align(h1, hR1), an.Power(a, hR1, 0.0)])
    np.testing.assert_allclose(ref.psi, 0.0, atol=1e-12)
    assert np.all(ref.case[:, 1] == an.Case.CONSTANT) and ref.holds.all()
    np.testing.assert_allclose(ref.spaces[0].measure(), 2 * np.pi)


def test_unsupported_order_is_its_own_error_and_supports_says_so_first():
    ax = np.eye(3)
    make = {"align": lambda: an.Align(ax[2], ax[0]), "power": lambda: an.Power(ax[1], ax[0]),
            "keep_in": lambda: an.KeepIn(ax[0], ax[1], 2.0),
            "keep_out": lambda: an.KeepOut(ax[0], ax[2], 0.5)}
    closed_form = 0
    for n in (1, 2, 3):
        for kinds in itertools.product(make, repeat=n):
            # the paper's orders: one alignment, first or right after a first power level
            expected = kinds.count("align") == 1 and (kinds[0] == "align"
                                                      or kinds[:2] == ("power", "align"))
            assert an.supports(kinds) is expected, kinds
            if expected:
                an.reference(np.eye(3), [make[k]() for k in kinds])
                closed_form += 1
                continue
            with pytest.raises(an.UnsupportedOrder) as e:
                an.reference(np.eye(3), [make[k]() for k in kinds])
            assert isinstance(e.value, an.InputError) and e.value.field == "requirements"
            assert e.value.kinds == kinds
    assert closed_form == 1 + (3 + 1) + (9 + 3)  # align [+ any 1 or 2 others] or power, align
    assert not an.supports(["align", "sun"]) and not an.supports(3) and not an.supports([])
    with pytest.raises(an.InputError) as e:  # not a requirement: bad input, not unsupported
        an.reference(np.eye(3), [an.Align(ax[2], ax[0]), "power"])
    assert not isinstance(e.value, an.UnsupportedOrder) and e.value.field == "requirements[1]"


def test_reprs_summarise(rng):
    BN, reqs = _scenarios(rng, 1000, ("align", "power", "keep_out"))
    ref = an.reference(BN, reqs)
    every = int(ref.holds.all(axis=-1).sum())
    assert 0 < every < 1000
    assert repr(ref) == (f"<Reference batch=(1000,) align>power>keep_out holds {every}/1000 "
                         "diagnostics=on>")
    lean = an.reference(BN[:1].reshape(3, 3), [type(r)(*(np.asarray(x)[0] for x in vars(r)
                                                          .values())) for r in reqs],
                        diagnostics=False)
    assert repr(lean).startswith("<Reference batch=() align>power>keep_out holds ")
    assert repr(lean).endswith(" diagnostics=off>")
    capacity = ref.spaces[1].start.shape[-1]
    assert repr(ref.spaces[1]) == f"<ArcSet shape=(1000,) capacity={capacity}>"
    one = ref.spaces[1].take(0).reshape(())
    arcs = one.to_list()
    assert repr(one) == "<ArcSet [" + ", ".join(f"({a:.6g}, {b:.6g})" for a, b in arcs) + "]>"
    for text in (repr(ref), repr(lean), repr(ref.spaces[0]), repr(one),
                 repr(an.ArcSet.circle(())), repr(an.ArcSet.circle((10, 100)))):
        assert len(text) < 200, text
    assert repr(an.ArcSet.circle(())) == "<ArcSet [(-3.14159, 3.14159)]>"


def test_as_rotation_is_scipys_rotation_of_the_reference(rng):
    """scipy to the reference and back: a current attitude built by scipy that already holds
    every requirement is the reference itself (psi = 0), and as_rotation returns it; its
    matrices are RN transposed, and it carries h1 of R onto hR1 in N."""
    r = Rotation.random(50, random_state=rng)
    BN = r.as_matrix().transpose(0, 2, 1)
    h1_B = random_units(rng, 50)
    hR1_N = r.apply(h1_B)  # where h1 points now: the alignment holds at BN
    ref = an.reference(BN, [an.Align(h1_B, hR1_N)])
    back = ref.as_rotation()
    assert back.shape == (50,)
    np.testing.assert_allclose((back * r.inv()).magnitude(), 0.0, atol=1e-12)
    random_ref = an.reference(random_dcms(rng, 50), [an.Align(h1_B, hR1_N)])
    rot = random_ref.as_rotation()
    np.testing.assert_allclose(rot.as_matrix(), np.swapaxes(random_ref.RN, -1, -2), atol=1e-15)
    np.testing.assert_allclose(rot.apply(h1_B), hR1_N, atol=1e-12)
    np.testing.assert_allclose(rot.inv().apply(hR1_N), h1_B, atol=1e-12)
    grid = an.reference(random_dcms(rng, 6).reshape(2, 3, 3, 3), [an.Align(h1_B[0], hR1_N[0])])
    assert grid.as_rotation().shape == (2, 3)


FIELDS = ("RN", "sigma_RN", "q_RN", "DN", "psi", "cosine", "violation", "margin", "holds",
          "case", "conflict", "alignment_error", "gamma", "alpha", "b_R_B", "epsilon",
          "array_flag")


def _degenerate_scenarios(rng):
    """(BN, h1, hR1, a, s, K, theta) rows at the method's edges: vectors along each other
    (r = 0), the alignment exactly reversed, K = 0, 1 and the tangencies K = cos(beta + delta)
    and cos(beta - delta) (the band touches the range of f at one point), cones of 0, pi/2, pi
    and tangent to the circle."""
    ax = np.eye(3)
    beta, delta = 0.3, 0.5
    a_t = np.array([0.0, np.sin(beta), np.cos(beta)])  # beta from h1 = z
    s_t = np.array([np.cos(delta), 0.0, np.sin(delta)])  # delta from hR1 = x
    rows = []
    for h1, hR1, a, s in [(ax[2], ax[2], ax[2], ax[0]), (ax[2], -ax[2], ax[0], ax[2]),
                          (ax[0], ax[0], ax[0], ax[0]), (ax[1], -ax[1], ax[0], ax[1]),
                          (ax[2], ax[0], a_t, s_t), (ax[2], ax[0], ax[0], ax[2])]:
        for K in (0.0, 1.0, np.cos(beta + delta), np.cos(beta - delta)):
            for theta in (0.0, np.pi / 2, np.pi, beta + delta):
                rows.append((h1, hR1, a, s, K, theta))
    BN = random_dcms(rng, len(rows))
    BN[::3] = np.eye(3)  # the alignment already exact, or exactly reversed
    return BN, [np.array([r[i] for r in rows]) for i in range(6)]


@pytest.mark.parametrize("power_first", [False, True])
def test_a_scenario_alone_and_inside_a_batch_give_the_same_bits(rng, power_first):
    """One scenario through the one-thread kernel and the float64 fast path (and again as
    Python lists) against the same scenario inside a batch large enough for the parallel
    kernel: every output identical, bit for bit, random and degenerate geometry."""
    BN_d, (h1, hR1, a, s, K, theta) = _degenerate_scenarios(rng)
    n_random = kernels.PARALLEL_MIN
    BN = np.concatenate([BN_d, random_dcms(rng, n_random)])
    h1, hR1, s, v = (np.concatenate([x, random_units(rng, n_random)]) for x in (h1, hR1, s, s))
    a = np.concatenate([a, random_units(rng, n_random)])
    K = np.concatenate([K, rng.choice([0.0, 0.2, 0.6], n_random)])
    theta = np.concatenate([theta, rng.uniform(0.0, np.pi, n_random)])
    b = np.cross(a, rng.normal(size=a.shape))
    N = len(BN)
    assert N >= kernels.PARALLEL_MIN
    reqs = [an.Align(h1, hR1), an.Power(a, s, K), an.KeepOut(h1[::-1].copy(), v, theta)]
    if power_first:
        reqs = [reqs[1], reqs[0], reqs[2]]
    array = an.ArrayGeometry(b, rng.uniform(-3, 3, N), rng.uniform(0, 1.5, N))
    batch = an.reference(BN, reqs, array)
    lean = an.reference(BN, reqs, array, diagnostics=False)
    picks = list(range(len(BN_d))) + list(rng.choice(np.arange(len(BN_d), N), 60, False))
    for i in picks:
        one = [type(r)(*(np.array(np.asarray(x)[i]) for x in vars(r).values()))
               for r in reqs]
        arr = an.ArrayGeometry(b[i], float(array.alpha_current[i]), array.sigma[i])
        as_lists = [type(r)(*(np.asarray(x)[i].tolist() for x in vars(r).values()))
                    for r in reqs]
        assert _single_inputs(BN[i], one, arr) is not None  # the float64 fast path, and not
        assert _single_inputs(BN[i].tolist(), as_lists, arr) is None  # for lists
        for single, diagnostics in ((an.reference(BN[i], one, arr), True),
                                    (an.reference(BN[i].tolist(), as_lists, arr), True),
                                    (an.reference(BN[i], one, arr, diagnostics=False), False)):
            whole = batch if diagnostics else lean
            for field in FIELDS:
                if field == "DN" and not diagnostics:
                    assert single.DN is None
                    continue
                x, y = getattr(single, field), getattr(whole, field)[i]
                assert x.shape == y.shape and x.tobytes() == y.tobytes(), (i, field)
            if not diagnostics:
                assert single.spaces is None
                continue
            for S1, SN in zip(single.spaces, whole.spaces, strict=True):
                k = S1.start.shape[-1]
                for part in ("start", "stop", "valid"):
                    assert (getattr(S1, part).tobytes()
                            == getattr(SN, part)[i, :k].tobytes()), (i, part)
                assert not SN.valid[i, k:].any()
