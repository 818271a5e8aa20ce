"""Built-in solver adapters and the registry: batching, conversions, failures, user code."""

from __future__ import annotations

import math
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import analytic
from comparisons import edge_cases, generators, metrics, scenario, verdict
from comparisons.errors import InputError
from comparisons.solvers import Solution, Solver, registry
from comparisons.solvers.analytic import AnalyticSolver
from comparisons.solvers.oracle import OracleSolver, oracle_problem
from comparisons.solvers.sampling import SamplingSolver

BUILTINS = [scenario.builtin(n) for n in scenario.builtin_names()]


def mixed() -> list[scenario.Scenario]:
    """Several orders and array settings interleaved, so grouping is exercised."""
    out = []
    for k, order in enumerate([("align", "power", "keep_out"), ("align", "keep_in"),
                               ("power", "align", "keep_out"), ("align", "power")]):
        out += generators.random_scenarios(4, seed=10 + k, order=order, array=k % 2 == 0)
    lib = edge_cases.library()
    out += lib[::7]
    return out[::2] + out[1::2]


def test_analytic_batch_equals_one_by_one() -> None:
    cases = mixed()
    solver = AnalyticSolver()
    together = solver.solve(cases)
    assert len(together) == len(cases)
    for s, sol in zip(cases, together, strict=True):
        alone = solver.solve([s])[0]
        assert sol.status == alone.status
        if sol.status == "ok":
            np.testing.assert_allclose(sol.RN, alone.RN, atol=1e-13)
            assert sol.spaces == alone.spaces
            assert (sol.alpha is None) == (s.array is None)


def test_analytic_solutions_hold_the_alignment_on_their_own_circle() -> None:
    for s, sol in zip(BUILTINS, AnalyticSolver().solve(BUILTINS), strict=True):
        assert sol.status == "ok"
        m = metrics.evaluate(s, sol.RN, sol.alpha)
        assert m["alignment_rad"] < 1e-12
        assert len(sol.spaces) == len(s.requirements) - 1
        DN = np.asarray(sol.extra["DN"])
        psi_frame = verdict.circle_frame(s, Solution("ok", RN=sol.RN, psi=sol.psi))
        np.testing.assert_allclose(psi_frame, DN, atol=1e-12)  # RN = PRV(h1, psi) DN


def test_analytic_support_declaration() -> None:
    solver = AnalyticSolver()
    lib = {s.name: s for s in edge_cases.library()}
    assert solver.supports(lib["order-power-first"])
    assert not solver.supports(lib["order-keep-first"])
    sol = solver.solve([lib["order-keep-first"]])[0]
    assert sol.status == "unsupported" and "order" in sol.message
    with pytest.raises(InputError) as info:
        solver.solve(["not a scenario"])  # type: ignore[list-item]
    assert info.value.field == "scenarios[0]"


def test_analytic_error_is_converted_and_isolated(monkeypatch) -> None:
    real = analytic.reference
    bad = BUILTINS[1].name

    def flaky(BN, requirements, array=None):
        if np.asarray(BN).shape[0] > 1:
            raise analytic.InputError("BN", "batch rejected")
        if np.allclose(BN[0], scenario.builtin(bad).BN):
            raise analytic.InputError("requirements[1].K", "made up")
        return real(BN, requirements, array)

    monkeypatch.setattr("comparisons.solvers.analytic.analytic.reference", flaky)
    sols = AnalyticSolver().solve(BUILTINS)
    by_name = dict(zip([s.name for s in BUILTINS], sols, strict=True))
    assert by_name[bad].status == "failed"
    assert by_name[bad].message.startswith("analytic.requirements[1].K:")
    assert all(s.status == "ok" for n, s in by_name.items() if n != bad)


def test_oracle_certifies_the_builtins_and_agrees_with_analytic() -> None:
    truth = OracleSolver().solve(BUILTINS)
    cand = AnalyticSolver().solve(BUILTINS)
    for s, t, c in zip(BUILTINS, truth, cand, strict=True):
        assert t.status == "ok" and t.certified
        assert t.extra["levels"]  # the evidence travels with the answer
        assert verdict.judge(s, c, t).outcome == "agree"


def test_oracle_failure_is_a_failed_solution(monkeypatch) -> None:
    def broken(problem, **kw):
        raise RuntimeError("IPOPT exploded")

    monkeypatch.setattr("comparisons.solvers.oracle.oracle.solve", broken)
    sol = OracleSolver().solve(BUILTINS[:1])[0]
    assert sol.status == "failed" and "IPOPT exploded" in sol.message
    assert verdict.judge(BUILTINS[0], sol, sol).outcome == "solver_error"


def test_oracle_input_error_is_converted(monkeypatch) -> None:
    import oracle

    def reject(requirements, BN):
        raise oracle.InputError("BN", "not a rotation")

    monkeypatch.setattr("comparisons.solvers.oracle.oracle.Problem", reject)
    with pytest.raises(InputError) as info:
        oracle_problem(BUILTINS[0])
    assert info.value.field == "oracle.BN"
    assert OracleSolver().solve(BUILTINS[:1])[0].message == "oracle.BN: not a rotation"


def test_sampling_spaces_match_analytic_on_the_builtins() -> None:
    sampled = SamplingSolver(extrema=True).solve(BUILTINS)
    cand = AnalyticSolver().solve(BUILTINS)
    for s, z, c in zip(BUILTINS, sampled, cand, strict=True):
        assert z.status == "ok" and len(z.spaces) == len(s.requirements) - 1
        assert z.extra["extrema"][0] is None and len(z.extra["extrema"]) == 3
        lo, hi = z.extra["extrema"][1]
        assert -1.0 <= lo <= hi <= 1.0
        assert verdict.judge_spaces(s, c, z, z.extra["extrema"]).outcome == "agree"


def test_sampling_needs_the_alignment_first() -> None:
    lib = {s.name: s for s in edge_cases.library()}
    sol = SamplingSolver().solve([lib["order-power-first"]])[0]
    assert sol.status == "unsupported"


# ------------------------------------------------------------------------ registry


def test_registry_builtins() -> None:
    assert registry.names() == ["analytic", "oracle", "sampling", "basilisk", "orekit",
                                "basilisk-twobody", "wahba-baseline"]
    for name in ("analytic", "oracle", "sampling", "orekit", "wahba-baseline"):
        solver = registry.get(name)
        assert solver.name == name and isinstance(solver, Solver)
    assert registry.get("sampling", extrema=True).extrema is True


def test_registry_options_after_a_colon() -> None:
    assert registry.get("sampling:extrema").extrema is True
    assert registry.get("sampling:extrema=false").extrema is False
    assert registry.parse_options("a, b=2, c=0.5, d=x") == {"a": True, "b": 2, "c": 0.5,
                                                           "d": "x"}
    for bad in ("analytic:no_such_option", "sampling:1x", "sampling:"):
        with pytest.raises(InputError) as info:
            registry.get(bad)
        assert info.value.field == "solver"


def test_registry_basilisk_option_expresses_a_power_bound() -> None:
    pytest.importorskip("Basilisk")
    s = scenario.builtin("psyche-cruise")
    assert s.power is not None and s.power.K > 0
    assert registry.get("basilisk").solve([s])[0].status == "unsupported"
    assert registry.get("basilisk:max_power_for_k").solve([s])[0].status == "ok"


def test_registry_basilisk_is_lazy() -> None:
    sys.modules.pop("comparisons.solvers.basilisk", None)
    registry.get("analytic")
    assert "comparisons.solvers.basilisk" not in sys.modules
    try:
        solver = registry.get("basilisk")
    except InputError as err:  # bsk not installed here
        assert err.field == "solver"
    else:
        assert solver.name == "basilisk"


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    (tmp_path / "my_solvers.py").write_text(textwrap.dedent("""
        import numpy as np
        from comparisons.solvers import Solution

        def current(scenarios):
            return [Solution("ok", RN=s.BN) for s in scenarios]

        def explode(scenarios):
            raise ZeroDivisionError("oops")

        def short(scenarios):
            return []

        class Identity:
            name = "identity"
            def supports(self, scenario):
                return True
            def solve(self, scenarios):
                return [Solution("ok", RN=np.eye(3)) for _ in scenarios]

        class NotASolver:
            pass

        NUMBER = 3
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "my_solvers"
    sys.modules.pop("my_solvers", None)


def test_user_function_and_class(user_module) -> None:
    solver = registry.get(f"{user_module}:current")
    sols = solver.solve(BUILTINS)
    for s, sol in zip(BUILTINS, sols, strict=True):
        assert sol.status == "ok"
        assert metrics.attitude_distance(sol.RN, s.BN) == 0.0
    assert registry.get(f"{user_module}:Identity").name == "identity"


def test_user_solver_failures_become_failed_solutions(user_module) -> None:
    sols = registry.get(f"{user_module}:explode").solve(BUILTINS)
    assert all(s.status == "failed" and "ZeroDivisionError" in s.message for s in sols)
    sols = registry.get(f"{user_module}:short").solve(BUILTINS)
    assert all(s.status == "failed" for s in sols)


@pytest.mark.parametrize("spec", ["nope", "nomodule_xyz:f", ":f", "my_solvers:",
                                  "my_solvers:missing", "my_solvers:NotASolver",
                                  "my_solvers:NUMBER", ""])
def test_registry_bad_names(user_module, spec: str) -> None:
    with pytest.raises(InputError) as info:
        registry.get(spec)
    assert info.value.field == "solver"


def test_registry_options_only_for_builtins(user_module) -> None:
    with pytest.raises(InputError):
        registry.get(f"{user_module}:current", grid=5)


def test_figure4_sweep_spaces_match_sampling() -> None:
    sweep = generators.k_sweep(*edge_cases.FIGURE4, [0.0, 0.2, 0.5, 0.777, 0.95, 1.0])
    cand = AnalyticSolver().solve(sweep)
    sampled = SamplingSolver().solve(sweep)
    for s, c, z in zip(sweep, cand, sampled, strict=True):
        v = verdict.judge_spaces(s, c, z)
        assert v.outcome == "agree", v
        # the measure of Psi grows with K (Figure 4), from two points to the whole circle
    measures = [metrics.measure(c.spaces[0]) for c in cand]
    assert measures[0] == 0.0 and measures == sorted(measures)
    assert measures[-1] == pytest.approx(2 * math.pi)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([("align", "power", "keep_out"),
                                                    ("align", "keep_in", "power"),
                                                    ("align", "power", "keep_in", "keep_out")]))
def test_random_spaces_agree_with_the_sampling_oracle(seed: int, order) -> None:
    s = generators.random_scenarios(1, seed=seed, order=order)[0]
    cand = AnalyticSolver().solve([s])[0]
    sampled = SamplingSolver().solve([s])[0]
    v = verdict.judge_spaces(s, cand, sampled)
    assert v.outcome == "agree", v


def test_analytic_spaces_are_analytics_own_lists() -> None:
    from comparisons.solvers.analytic import _array, _requirements

    batch = generators.random_scenarios(50, seed=4)
    ref = analytic.reference(np.array([s.BN for s in batch]), _requirements(batch),
                             array=_array(batch))
    for i, sol in enumerate(AnalyticSolver().solve(batch)):
        assert sol.spaces == [arcset.to_list(i) for arcset in ref.spaces]


@pytest.mark.parametrize("n", [5, 40])
def test_analytic_adapter_reads_each_batched_output_once_per_group(n, monkeypatch) -> None:
    """The adapter's cost per scenario must not grow with the batch (it once called
    ArcSet.to_list(i) per scenario, each reading every scenario's arcs: quadratic). Counted,
    not timed: one analytic.reference per group and one ArcSet.arcs per level, for 5 as
    for 40 scenarios, and no to_list."""
    calls = {"reference": 0, "arcs": 0, "to_list": 0}

    def counted(name, fn):
        def wrapper(*args, **kwargs):
            calls[name] += 1
            return fn(*args, **kwargs)
        return wrapper

    monkeypatch.setattr(analytic, "reference", counted("reference", analytic.reference))
    monkeypatch.setattr(analytic.ArcSet, "arcs", counted("arcs", analytic.ArcSet.arcs))
    monkeypatch.setattr(analytic.ArcSet, "to_list", counted("to_list", analytic.ArcSet.to_list))
    solutions = AnalyticSolver().solve(generators.random_scenarios(n, seed=6))
    assert calls == {"reference": 1, "arcs": 2, "to_list": 0}
    assert all(len(s.spaces) == 2 for s in solutions if s.status == "ok")
