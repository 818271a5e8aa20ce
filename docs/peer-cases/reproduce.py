"""Reproduce the figures of docs/orekit.md, docs/basilisk-twobody.md and docs/wahba.md.

    .venv/bin/python docs/peer-cases/reproduce.py --campaign /tmp/peers   # verdicts, table
    .venv/bin/python docs/peer-cases/reproduce.py --ulp                  # each case file
    .venv/bin/python docs/peer-cases/reproduce.py --wahba 40             # weight-ratio study

--campaign runs, in this process's worker pool, the default random 200 scenarios, the edge
library and the two-vector library (comparisons.peers.library(200)) through the three peers
and the analytic solver, judged against the oracle; it prints the verdict counts and the side-
by-side table. --ulp solves every case file here and 40 one-ulp changes of its
body and inertial vectors, printing the verdicts against the oracle.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

from comparisons import campaign, peers, scenario, verdict
from comparisons.solvers import registry
from comparisons.solvers.wahba import STUDY_RATIOS, weight_ratio_study

HERE = Path(__file__).parent
PEERS = ("orekit", "basilisk-twobody", "wahba-baseline")


def run_campaign(out: Path, workers: int) -> None:
    cases = Path(tempfile.gettempdir()) / "xcheck-two-vector-cases"  # fixed: the spec resumes
    cases.mkdir(exist_ok=True)
    paths = []
    for sc in peers.library(200):
        path = cases / f"{sc.name}.toml"
        scenario.dump(sc, path)
        paths.append(str(path))
    spec = campaign.CampaignSpec(
        name="peers",
        sources=(campaign.Source("random", {"n": 200, "seed": 0}),
                 campaign.Source("edge_cases"), campaign.Source("files", {"paths": paths})),
        solvers=(*PEERS, "analytic"),
    )
    result = campaign.run_campaign(spec, out, workers=workers, progress=True)
    counts: dict[str, Counter[str]] = {}
    for row in result.records:
        counts.setdefault(row["solver"], Counter())[row["verdict"]["outcome"]] += 1
    print(json.dumps({k: dict(v) for k, v in counts.items()}, indent=1))
    print(json.dumps(peers.peer_table(result.records, [*PEERS, "analytic"]), indent=1))
    for row in result.records:
        if row["solver"] in PEERS and row["verdict"]["outcome"] not in ("agree", "unsupported"):
            v = row["verdict"]
            print(row["solver"], row["scenario"], v["outcome"], v.get("level_name"),
                  v.get("amount"), row["message"][:60])


def one_ulp_changes(sc: scenario.Scenario, n: int, seed: int = 0) -> list[scenario.Scenario]:
    """n copies of sc with each component of every body and inertial vector moved by one ulp
    up or down."""
    from dataclasses import replace

    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        reqs = []
        for r in sc.requirements:
            moved = [tuple(float(x) for x in np.nextafter(v, rng.choice([-1.0, 1.0], size=3)
                                                          * np.inf))
                     for v in (np.asarray(r.body_B), np.asarray(r.inertial_N))]
            reqs.append(replace(r, body_B=moved[0], inertial_N=moved[1]))
        out.append(replace(sc, name=f"{sc.name}-ulp{i}", requirements=tuple(reqs)))
    return out


def ulp(n: int) -> None:
    oracle = registry.get("oracle")
    for path in sorted(HERE.glob("*.toml")):
        sc = scenario.load(path)
        batch = [sc, *one_ulp_changes(sc, n)]
        truths = oracle.solve(batch)
        for name in PEERS:
            sols = registry.get(name).solve(batch)
            verdicts = [verdict.judge(s, x, t) for s, x, t in zip(batch, sols, truths,
                                                                    strict=True)]
            seen = Counter(f"{v.outcome}:{v.level_name}" if v.level_name else v.outcome
                           for v in verdicts)
            sizes = [v.amount for v in verdicts if v.amount is not None]
            size = f" amount {min(sizes):.3g} .. {max(sizes):.3g}" if sizes else ""
            print(f"{path.name} {name}: as written {seen_first(verdicts)}; "
                  f"with {n} ulp changes {dict(seen)}{size}")


def seen_first(verdicts: list[verdict.Verdict]) -> str:
    v = verdicts[0]
    return v.outcome + (f" at {v.level_name} by {v.amount:.3g}" if v.amount is not None else "")


def wahba(n: int) -> None:
    scenarios = peers.random_two_vector(n)
    truths = registry.get("oracle").solve(scenarios)
    for row in weight_ratio_study(scenarios, truths, STUDY_RATIOS):
        print(json.dumps(row))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", type=Path, metavar="OUT")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ulp", nargs="?", type=int, const=40, metavar="N")
    parser.add_argument("--wahba", type=int, metavar="N")
    args = parser.parse_args()
    if args.campaign:
        run_campaign(args.campaign, args.workers)
    if args.ulp:
        ulp(args.ulp)
    if args.wahba:
        wahba(args.wahba)


if __name__ == "__main__":
    main()
