"""IPOPT's CPU-time cap (oracle.nlp.MAX_CPU_SECONDS, IPOPT's `max_cpu_time`) stops a run,
deterministically: on a level certain to need many ticks of CPU before IPOPT can finish it.

IPOPT compares the CPU time it reads (getrusage) with its cap at every iteration. A run whose
whole work fits between two ticks of a coarse CPU clock can read 0 s throughout and finish
under any cap, which is why a test on ordinary oracle levels (a few milliseconds each) cannot
count on the cap. This level holds HELD_ROWS quadratic rows: every iteration evaluates and
factorises a KKT system of that size, so that the uncapped run takes 10 iterations of about
16 ms each (0.16 s of CPU on the reference host: 16 ticks of a 100 Hz clock, 40 of a 250 Hz
one; building the solver takes another 1.1 s). Capped at CAP_SECONDS, the run cannot finish
without the clock advancing past the cap at one of its iterations: IPOPT must stop it with
`Maximum_CpuTime_Exceeded` (on a fine clock at its first iteration check), which
oracle.nlp reports as a failed run (never a certificate; the oracle turns a level without a
successful run into an uncertified one, as the iteration-cap test in test_campaigns_die.py
checks through a whole campaign chunk)."""

from __future__ import annotations

import numpy as np
import pytest

HELD_ROWS = 3000
CAP_SECONDS = 1e-6


@pytest.fixture
def nlp(monkeypatch):
    """oracle.nlp with its solvers rebuilt after the test (the cap is a build option)."""
    from oracle import nlp

    monkeypatch.setattr(nlp, "_SOLVERS", {})
    return nlp


def heavy_level(nlp):
    """A start, HELD_ROWS held rows that the start meets (random forms of norm about 4,
    bounds +-1e3) and a current requirement the start violates (q^T Mc q >= 5)."""
    rng = np.random.default_rng(2026)

    def form():
        A = rng.normal(size=(4, 4))
        return (A + A.T) / 2

    rows = [nlp.Row(form(), -1e3, 1e3) for _ in range(HELD_ROWS)]
    return np.array([1.0, 0.0, 0.0, 0.0]), rows, nlp.Row(form(), 5.0, np.inf)


def test_ipopt_stops_a_run_at_its_cpu_cap(nlp, monkeypatch):
    q0, rows, current = heavy_level(nlp)
    free = nlp.solve_level(q0, rows, current)
    assert free.success and free.iterations >= 5, free  # the run the cap must cut short
    monkeypatch.setattr(nlp, "MAX_CPU_SECONDS", CAP_SECONDS)
    monkeypatch.setattr(nlp, "_SOLVERS", {})
    capped = nlp.solve_level(q0, rows, current)
    assert capped.status == "Maximum_CpuTime_Exceeded", capped
    assert not capped.success and capped.iterations < free.iterations
