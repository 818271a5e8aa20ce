"""Determinism: the same seed gives the same scenarios and bit-identical analytic results in
separate processes (different hash seeds); the oracle agrees with itself within its stated
tolerances."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
from reliability_helpers import ROOT

from comparisons import edge_cases, generators, scenario
from comparisons.scenario import Tolerances

ANALYTIC_SCRIPT = """
import json, sys
import numpy as np
from comparisons import generators, scenario
from comparisons.solvers.analytic import AnalyticSolver
scs = generators.random_scenarios(60, seed=int(sys.argv[1]))
out = {"scenarios": [scenario.dumps_json(s) for s in scs], "solutions": []}
for s in AnalyticSolver().solve(scs):
    bits = [float(x).hex() for x in np.ravel(s.RN)] if s.RN is not None else None
    out["solutions"].append({"status": s.status, "RN": bits,
                             "psi": None if s.psi is None else float(s.psi).hex(),
                             "alpha": None if s.alpha is None else float(s.alpha).hex(),
                             "spaces": [[[float(a).hex(), float(b).hex()] for a, b in lvl]
                                        for lvl in (s.spaces or [])]})
print(json.dumps(out))
"""

ORACLE_SCRIPT = """
import json
from comparisons import generators
from comparisons.solvers.oracle import OracleSolver
scs = generators.random_scenarios(6, seed=3)
print(json.dumps([{"RN": s.RN.tolist(), "violations": s.extra["violations"],
                   "certified": s.certified} for s in OracleSolver().solve(scs)]))
"""


def run(script: str, *args: str, hash_seed: str = "0") -> dict:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed}
    proc = subprocess.run([sys.executable, "-c", script, *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300, check=True)
    return json.loads(proc.stdout)


def test_same_seed_same_scenarios_and_bit_identical_analytic_results():
    first = run(ANALYTIC_SCRIPT, "42", hash_seed="0")
    second = run(ANALYTIC_SCRIPT, "42", hash_seed="12345")
    assert len(first["scenarios"]) == 60
    assert first == second
    assert sum(s["status"] == "ok" for s in first["solutions"]) >= 50
    other = run(ANALYTIC_SCRIPT, "43")
    assert other["scenarios"] != first["scenarios"]


def test_scenario_sources_are_deterministic_in_process():
    assert generators.random_scenarios(30, seed=9) == generators.random_scenarios(30, seed=9)
    assert edge_cases.library() == edge_cases.library()
    assert generators.figure2_grid(5, 4) == generators.figure2_grid(5, 4)
    sc = generators.random_scenarios(5, seed=9)
    assert [scenario.loads_json(scenario.dumps_json(s)) for s in sc] == sc


def test_oracle_agrees_with_itself_across_processes_within_its_tolerance():
    tol = Tolerances()
    a, b = run(ORACLE_SCRIPT), run(ORACLE_SCRIPT, hash_seed="777")
    assert len(a) == len(b) == 6
    for x, y in zip(a, b, strict=True):
        assert x["certified"] == y["certified"]
        assert np.max(np.abs(np.subtract(x["violations"], y["violations"]))) <= tol.violation
        RN, RN2 = np.array(x["RN"]), np.array(y["RN"])
        angle = np.arccos(np.clip((np.trace(RN @ RN2.T) - 1) / 2, -1, 1))
        assert angle <= tol.attitude_rad
