"""Bad input raises analytic.InputError naming the field; extreme magnitudes normalise."""

from __future__ import annotations

import numpy as np
import pytest

import analytic as an

ALIGN = an.Align([0, 0, 1], [1, 0, 0])
POWER = an.Power([0, 1, 0], [0.6, 0.8, 0], 0.1)


@pytest.mark.parametrize("reqs,array,field", [
    ([an.Align([0, 0, 0], [1, 0, 0])], None, "requirements[0].u_B"),
    ([an.Align([0, 0, 1], [np.nan, 0, 0])], None, "requirements[0].v_N"),
    ([an.Align([0, 0, 1], [np.inf, 0, 0])], None, "requirements[0].v_N"),
    ([an.Align([0, 0, 1], [1, 0])], None, "requirements[0].v_N"),
    ([an.Align("up", [1, 0, 0])], None, "requirements[0].u_B"),
    ([ALIGN, an.Power([0, 1, 0], [1, 0, 0], 1.5)], None, "requirements[1].K"),
    ([ALIGN, an.Power([0, 1, 0], [1, 0, 0], -0.1)], None, "requirements[1].K"),
    ([ALIGN, an.KeepOut([0, 1, 0], [1, 0, 0], 4.0)], None, "requirements[1].theta"),
    ([ALIGN, an.KeepIn([0, 1, 0], [1, 0, 0], -0.1)], None, "requirements[1].theta"),
    ([ALIGN, POWER], an.ArrayGeometry([0, 1, 0.01], 0.0), "array.b_B"),
    ([ALIGN, POWER], an.ArrayGeometry([1, 0, 0], np.nan), "array.alpha_current"),
    ([ALIGN, POWER], an.ArrayGeometry([1, 0, 0], 0.0, 2.0), "array.sigma"),
    ([ALIGN], an.ArrayGeometry([1, 0, 0], 0.0), "array"),
    ([], None, "requirements"),
    ([ALIGN, "power"], None, "requirements[1]"),
])
def test_bad_requirement_inputs_name_the_field(reqs, array, field):
    with pytest.raises(an.InputError) as e:
        an.reference(np.eye(3), reqs, array)
    assert e.value.field == field
    assert isinstance(e.value, ValueError) and str(e.value).startswith(field)


@pytest.mark.parametrize("BN", [np.eye(3) * 2, np.diag([1.0, 1.0, -1.0]), np.ones((3, 2)),
                                np.full((3, 3), np.nan)])
def test_bad_attitude(BN):
    with pytest.raises(an.InputError) as e:
        an.reference(BN, [ALIGN])
    assert e.value.field == "BN"


@pytest.mark.parametrize("value", ["no", 0, None])
def test_diagnostics_must_be_a_bool(value):
    with pytest.raises(an.InputError) as e:
        an.reference(np.eye(3), [ALIGN, POWER], diagnostics=value)
    assert e.value.field == "diagnostics"


def test_empty_batch():
    with pytest.raises(an.InputError) as e:
        an.reference(np.zeros((0, 3, 3)), [an.Align(np.zeros((0, 3)), [1, 0, 0])])
    assert e.value.field == "BN"


def test_batch_shapes_that_do_not_broadcast():
    with pytest.raises(an.InputError) as e:
        an.reference(np.eye(3), [an.Align(np.ones((2, 3)), np.ones((3, 3)))])
    assert e.value.field == "requirements"


def test_public_functions_validate():
    with pytest.raises(an.InputError) as e:
        an.power_space(0.1, 0.2, 0.3, 2.0)
    assert e.value.field == "K"
    with pytest.raises(an.InputError) as e:
        an.keepout_space(0.1, 0.2, np.nan, 0.3)
    assert e.value.field == "F"
    with pytest.raises(an.InputError) as e:
        an.best_incidence(-0.1, 1.0)
    assert e.value.field == "beta"
    with pytest.raises(an.InputError) as e:
        an.optimal_pra(0.1, [np.inf], 0.2)
    assert e.value.field == "B"


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1.0, 1e200, 1e300])
def test_extreme_magnitudes_normalise(scale):
    s = np.array([0.6, 0.8, 0.0]) * scale
    ref = an.reference(np.eye(3), [an.Align(np.array([0, 0, 1.0]) * scale, [1e300, 0, 0]),
                                   an.Power(np.array([0, 1.0, 0]) * scale, s, 0.0)],
                       an.ArrayGeometry(np.array([1.0, 0, 0]) * scale, 0.0))
    assert np.all(np.isfinite(ref.RN)) and ref.alignment_error <= 1e-15
    assert np.all(ref.holds)
    # with a subnormal vector too
    ref2 = an.reference(np.eye(3), [an.Align([5e-324, 0, 0], [0, 1, 0])])
    assert ref2.alignment_error <= 1e-15


def _batch_with_defect(field: str | None, i: int = 0, n: int = 5000):
    """A good batch of n alignment-power-keep-out scenarios, every input a full array, with one
    bad value at scenario i in `field` (none if None)."""
    rng = np.random.default_rng(3)
    BN = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    a = np.tile([0.0, 1.0, 0.0], (n, 1))
    reqs = {"requirements[0].u_B": np.tile([0.0, 0.0, 1.0], (n, 1)),
            "requirements[0].v_N": rng.normal(size=(n, 3)),
            "requirements[1].u_B": a, "requirements[1].v_N": rng.normal(size=(n, 3)),
            "requirements[1].K": np.full(n, 0.2),
            "requirements[2].u_B": rng.normal(size=(n, 3)),
            "requirements[2].v_N": rng.normal(size=(n, 3)),
            "requirements[2].theta": np.full(n, 0.5),
            "array.b_B": np.tile([1.0, 0.0, 0.0], (n, 1)), "array.alpha_current": np.zeros(n),
            "array.sigma": np.full(n, 0.3)}
    bad = {"u_B": 0.0, "v_N": np.nan, "K": 1.5, "theta": 4.0, "b_B": [1.0, 0.1, 0.0],
           "alpha_current": np.inf, "sigma": 2.0}
    if field == "BN":
        BN[i] = 2.0 * np.eye(3)
    elif field is not None:
        reqs[field][i] = bad[field.split(".")[-1]]
    r = reqs
    requirements = [an.Align(r["requirements[0].u_B"], r["requirements[0].v_N"]),
                    an.Power(r["requirements[1].u_B"], r["requirements[1].v_N"],
                             r["requirements[1].K"]),
                    an.KeepOut(r["requirements[2].u_B"], r["requirements[2].v_N"],
                               r["requirements[2].theta"])]
    return BN, requirements, an.ArrayGeometry(r["array.b_B"], r["array.alpha_current"],
                                              r["array.sigma"])


FIELDS = ["BN", "requirements[0].u_B", "requirements[0].v_N", "requirements[1].u_B",
          "requirements[1].v_N", "requirements[1].K", "requirements[2].u_B",
          "requirements[2].v_N", "requirements[2].theta", "array.b_B", "array.alpha_current",
          "array.sigma"]


def _swap_first_two(field: str) -> str:
    """The field's name once requirements 0 and 1 trade places."""
    return field.replace("[0]", "[x]").replace("[1]", "[0]").replace("[x]", "[1]")


@pytest.mark.parametrize("power_first", [False, True])
@pytest.mark.parametrize("i", [0, 3777, 4999])  # first, deep in the eighth block, last
@pytest.mark.parametrize("field", FIELDS)
def test_compiled_check_names_the_field_of_a_defect_deep_in_a_batch(field, i, power_first):
    from analytic.reference import _solve_compiled

    BN, reqs, array = _batch_with_defect(field, i=i)
    if power_first:  # (power, align, keep): the same defect under its new index
        reqs, field = [reqs[1], reqs[0], *reqs[2:]], _swap_first_two(field)
    with pytest.raises(an.InputError) as fast:  # the kernel's own check, before numpy's
        _solve_compiled(BN, reqs, int(power_first), array, diagnostics=True)
    assert fast.value.field == field
    with pytest.raises(an.InputError) as e:  # the public call: numpy's message
        an.reference(BN, reqs, array)
    assert e.value.field == field
    assert "compiled" not in str(e.value)


def test_good_batch_passes_the_compiled_check():
    ref = an.reference(*_batch_with_defect(None))
    assert ref.RN.shape == (5000, 3, 3)
    assert np.all(np.isfinite(ref.RN)) and np.all(ref.alignment_error <= 1e-12)
    # the inputs that are the same for every scenario (the attitude, the array's, the body
    # axes, K and theta) given once (the kernel reads their one row for every scenario): the
    # same result
    _, reqs, _ = _batch_with_defect(None)
    once = [an.Align([0.0, 0.0, 1.0], reqs[0].v_N), an.Power([0.0, 1.0, 0.0], reqs[1].v_N, 0.2),
            an.KeepOut(reqs[2].u_B, reqs[2].v_N, 0.5)]
    same = an.reference(np.eye(3), once, an.ArrayGeometry([1.0, 0.0, 0.0], 0.0, 0.3))
    for key in ("RN", "psi", "cosine", "case", "conflict", "alignment_error", "alpha"):
        assert np.array_equal(getattr(same, key), getattr(ref, key)), key
    for A, B in zip(same.spaces, ref.spaces, strict=True):
        assert np.array_equal(A.start, B.start) and np.array_equal(A.valid, B.valid)


def test_the_kernel_is_compiled_for_one_signature():
    from analytic import kernels

    v = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    readonly = np.broadcast_to([0.6, 0.8, 0.0], (2, 3))
    strided = np.eye(3, 6)[:, ::2]
    for BN, u in ((np.eye(3), [0, 0, 1]), (np.stack([np.eye(3)] * 2), v),
                  (np.broadcast_to(np.eye(3), (2, 3, 3)), readonly),
                  (np.eye(3, dtype=np.float32), strided[0]), (np.eye(3).T, v[0].astype(int))):
        an.reference(BN, [an.Align(u, [1, 0, 0]), an.Power([0, 1, 0], readonly, 0.1)],
                     an.ArrayGeometry(strided[0], 0))
    cones = [an.KeepOut(u, [0, 1, 0], 0.1 * k) for k in range(kernels.MAX_LEVELS - 1)]
    for L in range(1, kernels.MAX_LEVELS + 1):  # any number of requirements up to the fixed one
        an.reference(np.eye(3), [an.Align([0, 0, 1], v), *cones[:L - 1]], diagnostics=L % 2 == 0)
    assert len(kernels.solve_aligned_serial.signatures) == 1


def test_more_requirements_than_the_kernel_takes_go_to_numpy():
    """A ninth requirement that always holds (a keep-out cone of angle 0) leaves the other
    eight levels as the kernel solves them."""
    from analytic import kernels

    rng = np.random.default_rng(5)
    n = 300
    BN = an.frames.mrp_to_dcm(rng.uniform(-0.4, 0.4, (n, 3)))
    h1 = np.array([0.0, 0.0, 1.0])
    s_N = rng.normal(size=(n, 3))
    reqs = [an.Align(h1, rng.normal(size=(n, 3))), an.Power([0, 1, 0], s_N, 0.2)]
    reqs += [an.KeepOut(rng.normal(size=(n, 3)), s_N, 0.3) for _ in range(kernels.MAX_LEVELS - 2)]
    assert len(reqs) == kernels.MAX_LEVELS
    eight = an.reference(BN, reqs)
    nine = an.reference(BN, [*reqs, an.KeepOut(h1, np.cross(s_N, [1.0, 0, 0]), 0.0)])
    assert nine.violation.shape == (n, kernels.MAX_LEVELS + 1)
    assert np.all(nine.holds[:, -1])
    np.testing.assert_allclose(nine.RN, eight.RN, atol=1e-12)
    assert np.array_equal(nine.case[:, :-1], eight.case)
    assert np.array_equal(nine.conflict[:, :-1], eight.conflict)
