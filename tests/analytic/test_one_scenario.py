"""One scenario (batch shape ()) through analytic.reference: the packed kernel
(kernels.solve_one) names the field it rejects as the batch kernel does, and gives what the
one-thread batch kernel gives on the same scenario, whatever form the inputs come in."""

from __future__ import annotations

import numpy as np
import pytest
from test_errors import FIELDS, _batch_with_defect, _swap_first_two

import analytic as an
from analytic.reference import _single_inputs, _solve_compiled


def _one(BN, reqs, array, i=0, as_lists=False):
    """Scenario i of a batch as a scenario of its own (float64 arrays, or Python lists)."""
    def pick(x):
        x = np.asarray(x)[i]
        return x.tolist() if as_lists else np.array(x)

    return (pick(BN), [type(r)(*(pick(x) for x in vars(r).values())) for r in reqs],
            an.ArrayGeometry(*(pick(x) for x in vars(array).values())))


@pytest.mark.parametrize("as_lists", [False, True])
@pytest.mark.parametrize("power_first", [False, True])
@pytest.mark.parametrize("field", FIELDS)
def test_the_packed_kernel_names_the_field_it_rejects(field, power_first, as_lists):
    BN, reqs, array = _one(*_batch_with_defect(field, n=1), as_lists=as_lists)
    if power_first:
        reqs, field = [reqs[1], reqs[0], *reqs[2:]], _swap_first_two(field)
    assert (_single_inputs(BN, reqs, array) is None) == as_lists  # both packings are checked
    with pytest.raises(an.InputError) as fast:
        _solve_compiled(BN, reqs, int(power_first), array, diagnostics=False)
    assert fast.value.field == field
    with pytest.raises(an.InputError) as e:
        an.reference(BN, reqs, array)
    assert e.value.field == field


@pytest.mark.parametrize("diagnostics", [False, True])
def test_one_scenario_is_the_batch_kernels_answer_for_it(diagnostics):
    """Every field of 40 scenarios solved alone equals the same scenario in a batch of 40 (the
    one-thread kernel), bit for bit; fields the call does not ask for are None alike."""
    BN, reqs, array = _batch_with_defect(None, n=40)
    batch = an.reference(BN, reqs, array, diagnostics=diagnostics)
    without = an.reference(BN, reqs[:1], diagnostics=diagnostics)  # no power, no array
    for i in range(40):
        for whole, single in ((batch, an.reference(*_one(BN, reqs, array, i),
                                                   diagnostics=diagnostics)),
                              (without, an.reference(BN[i], _one(BN, reqs[:1], array, i)[1],
                                                     diagnostics=diagnostics))):
            for name, x in vars(single).items():
                y = getattr(whole, name)
                if name == "kinds":
                    assert x == y
                elif name == "spaces":
                    assert (x is None) == (y is None) == (not diagnostics)
                    for S1, SN in zip(x or (), y or (), strict=True):
                        k = S1.start.shape[-1]
                        assert S1.shape == () and S1.start.tobytes() == SN.start[i, :k].tobytes()
                        assert S1.valid.tobytes() == SN.valid[i, :k].tobytes()
                elif y is None:
                    assert x is None, name
                else:
                    assert x.shape == y.shape[1:] and x.tobytes() == y[i].tobytes(), name


def test_the_one_thread_kernel_has_its_own_helpers_inlining_only_those_taking_arrays():
    """What a first run compiles (the one-thread batch kernel, which one scenario runs too) is
    the threaded kernel's source with its own copies of the helpers: the ones taking arrays
    inlined at the IR level, the scalar and tuple ones called (the compile's cost,
    docs/performance.md); the threaded kernel keeps every helper inlined. That both give the
    same bits is tests/analytic/test_reference.py's alone-against-batch test."""
    from analytic import kernels

    serial = kernels.solve_aligned_serial.py_func.__globals__
    threaded = kernels.solve_aligned.py_func.__globals__
    assert kernels.solve_aligned_serial.py_func.__code__ is kernels.solve_aligned.py_func.__code__
    for name in ("refine", "band", "nearest", "points", "quaternion", "_unit_row", "dcm_defect"):
        assert serial[name].targetoptions["inline"] == "always", name  # take arrays
    for name in ("wrap", "small_atan2", "half_widths", "_mm", "prv", "align_frame", "tilt",
                 "circle_terms", "unit3", "bounds"):
        assert serial[name].targetoptions["inline"] == "never", name  # scalars and tuples
    for name in ("refine", "wrap", "_mm", "align_frame", "flat_relaxed"):
        copy, original = serial[name], threaded[name]
        assert copy is not original and copy.py_func.__code__ is original.py_func.__code__
        assert copy.py_func.__globals__ is serial  # its own callees are the copies too
        assert original.targetoptions.get("inline", "never") == (
            "never" if name == "flat_relaxed" else "always")
