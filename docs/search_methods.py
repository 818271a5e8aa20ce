"""Differential evolution against the seeded evolutionary loop of `xcheck search`.

`search_methods.py EVALS SEED...`: for the candidates `basilisk` and the printed Eq. (7)
(tests/comparisons/broken_eq7.py), both methods, each seed, a search of EVALS evaluations with
the analytic solver as the truth (cheap; the comparison is of the optimisers), population 16,
in process; prints the best excess after each quarter of the budget, per run and as the
median over the seeds. The figures of docs/search.md.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from comparisons import search

ROOT = Path(__file__).resolve().parents[1]
CANDIDATES = ("basilisk", "broken_eq7:solve")


def main() -> None:
    """Run every search and print the table."""
    sys.path.insert(0, str(ROOT / "tests" / "comparisons"))  # broken_eq7
    evals, seeds = int(sys.argv[1]), [int(x) for x in sys.argv[2:]] or [1, 2, 3]
    at = [evals * q // 4 for q in (1, 2, 3, 4)]
    search.SHRINK_EVALS = 0  # no shrinking of the worst cases: not what is measured
    with tempfile.TemporaryDirectory() as tmp:
        for cand in CANDIDATES:
            family = "section3" if cand == "basilisk" else "general"
            for method in search.METHODS:
                finals = []
                for seed in seeds:
                    config = search.SearchConfig(cand, "analytic", family, seed, 16,
                                                 method=method)
                    result = search.run_search(config, Path(tmp) / f"{cand}-{method}-{seed}",
                                               budget_evals=evals, workers=0)
                    curve = result.best_curve()
                    finals.append([curve[min(n, len(curve)) - 1] for n in at])
                    print(f"{cand} {method} seed {seed}: " + " ".join(
                        f"{x:.3g}" for x in finals[-1]), flush=True)
                med = np.median(finals, axis=0)
                print(f"MEDIAN {cand} {method} after {at}: " + " ".join(f"{x:.3g}" for x in med),
                      flush=True)


if __name__ == "__main__":
    main()
