"""The oracle's certified answers against the sampling truth on the adversarial families.

For every align-first scenario of `comparisons.generators.random_scenarios(n, seed, family=F)`
the oracle (`oracle.solve`) and the sampling check (`oracle.sample`) are run; every level the
oracle certifies, and its tie-break, is compared with the sampled optimum at the final
attitude (the tie-break: sin^2(slew / 2) of the sampled attitude nearest [BN]). A certified
level better than sampling by more than BAR, or an `ill_conditioned` one by more than BAR
plus its stated rounding gain (`Level.rounding`), is a certificate that is not right to its
figure (the count must be 0).

    python tests/oracle/truth_vs_sampling.py [N] [FAMILY ...]

prints one line per family (with how many levels each certificate covered), one per
offending level and one per ill-conditioned level.
"""

from __future__ import annotations

import sys
from collections import Counter

from comparisons import generators
from comparisons.solvers.oracle import oracle_problem
from oracle import sample, solve
from oracle.attitude import quaternion_from_dcm

BAR = 1e-10


def check(family: str, n: int, seed: int = 0
          ) -> tuple[int, int, list[str], list[str], Counter]:
    """(scenarios compared, certified levels compared, offending levels as lines,
    ill-conditioned levels as lines, levels per certificate and status). A level is offending
    when certified and better than sampling by more than BAR, or ill-conditioned and better
    by more than BAR plus its stated rounding gain."""
    compared, levels, bad, ill, kinds = 0, 0, [], [], Counter()
    for sc in generators.random_scenarios(n, seed=seed, family=family):
        problem = oracle_problem(sc)
        if not problem.aligned_first:
            continue
        sol, sampled = solve(problem), sample(problem)
        compared += 1
        q_BN = quaternion_from_dcm(problem.BN)
        tie = 1.0 - float(quaternion_from_dcm(sampled.RN) @ q_BN) ** 2
        for lv, best in zip(sol.all_levels, [*sampled.optimum, tie], strict=True):
            kinds[lv.certificate or lv.status if lv.certified else lv.status] += 1
            if lv.status == "ill_conditioned":
                ill.append(f"  {sc.name} level {lv.index}: rounding {lv.rounding:.3g}, "
                           f"better than sampling by {best - lv.violation:.3g}")
                if lv.violation < best - BAR - lv.rounding:
                    bad.append(ill[-1] + " (beyond its figure)")
            if not lv.certified:
                continue
            levels += 1
            if lv.violation < best - BAR:
                bad.append(f"  {sc.name} level {lv.index}:{lv.kind} oracle {lv.violation:.6e} "
                           f"sampling {best:.6e} (better by {best - lv.violation:.3g}) "
                           f"[{sc.notes.split(': ')[-1]}] "
                           + " | ".join(f"{x.index}:{x.status} v={x.value:.3g} "
                                        f"ex={x.hold_excess:.2g} {x.note}" for x in sol.levels))
    return compared, levels, bad, ill, kinds


def main(argv: list[str]) -> int:
    n = int(argv[0]) if argv else 400
    families = argv[1:] or list(generators.ADVERSARIAL_FAMILIES)
    total = 0
    for family in families:
        compared, levels, bad, ill, kinds = check(family, n)
        total += len(bad)
        print(f"{family}: {compared} scenarios, {levels} certified levels, {len(bad)} better "
              f"than sampling by more than {BAR:g} (beyond the stated figure), "
              f"{len(ill)} ill-conditioned levels; levels by certificate or status: "
              f"{dict(kinds.most_common())}", flush=True)
        for line in bad + ill:
            print(line, flush=True)
    print(f"total {total}")
    return 1 if total else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
