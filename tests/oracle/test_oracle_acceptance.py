"""The oracle's acceptance on seeded random problems: certified or flagged, never silently wrong.

The default run uses a SMALLER SEEDED SUBSET (60 align-power-keep_out, 20 power-first, 20 with
two keep-out cones) so that it takes well under a minute; the full 1000 / 200 / 200 run is
`.venv/bin/python bench/bench_oracle.py --acceptance` and the test marked slow below.
Truth for the align-first families is the sampling check (dense grid, bracketed roots); the
bound certifies each level independently of both.
"""

from __future__ import annotations

import pytest

from oracle import acceptance

SUBSET = {"apk": 60, "pak": 20, "apkk": 20}
FULL = {"apk": 1000, "pak": 200, "apkk": 200}


def check(fig: acceptance.Figures) -> None:
    assert fig.silently_wrong == 0, fig.failures
    assert fig.disagree == 0, fig.failures          # IPOPT and sampling agree to 1e-10
    assert fig.worst_alignment <= 1e-10
    # 99.5 % of levels certified, with at least one flagged level allowed in a small subset.
    assert fig.levels - fig.certified <= max(1, int(0.005 * fig.levels)), fig.failures


@pytest.mark.parametrize("family", sorted(SUBSET))
def test_seeded_subset(family):
    fig = acceptance.run(family, SUBSET[family], seed=1)
    check(fig)
    if family != "pak":
        assert fig.compared == fig.levels


@pytest.mark.slow
@pytest.mark.parametrize("family", sorted(FULL))
def test_full_acceptance(family):
    fig = acceptance.run(family, FULL[family])
    check(fig)
    assert fig.certified_fraction >= 0.995, fig.failures
