"""A campaign SIGKILLed while writing manifest.json (before any result) leaves a torn manifest:
the manifest is written atomically, and a torn one with no results is rewritten on resume.
"""

import json

from comparisons import campaign, cli

SPEC = ["campaign", "--name", "m", "--k-sweep", "0.2", "0.1", "-0.3", "3", "--workers", "0",
        "--quiet"]


def test_torn_manifest_without_results_is_rewritten(tmp_path):
    reference = tmp_path / "reference"
    assert cli.main([*SPEC, "--out", str(reference)]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    torn = tmp_path / "torn"
    torn.mkdir()
    text = (reference / campaign.MANIFEST).read_text()
    (torn / campaign.MANIFEST).write_text(text[: len(text) // 2])
    assert cli.main([*SPEC, "--out", str(torn)]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    assert json.loads((torn / campaign.MANIFEST).read_text())["spec"] == \
        json.loads(text)["spec"]

    def rows(d):
        return [{k: v for k, v in json.loads(line).items() if "seconds" not in k}
                for line in (d / campaign.RESULTS).read_text().splitlines()]

    assert rows(torn) == rows(reference)
