"""File-system errors (a file where the output folder should be, a name too long for the file
system, no space left) give one line on stderr and exit 2, never a traceback; after running
out of space, the resume gives the rows of an uninterrupted run."""

from __future__ import annotations

import errno
import json

import pytest

from comparisons import campaign, cli
from comparisons.campaign import store

K_SWEEP = ["campaign", "--k-sweep", "0.2", "0.1", "-0.3", "3", "--truth", "sampling",
           "--chunk-size", "1", "--workers", "0", "--quiet"]


def one_line_exit_2(capsys, args) -> str:
    assert cli.main(args) == cli.EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


@pytest.mark.parametrize("where", ["a-file", "a-file/below", "x" * 300])
def test_an_output_folder_that_cannot_be_one_is_one_line_exit_2(tmp_path, capsys, where):
    (tmp_path / "a-file").write_text("not a folder")
    err = one_line_exit_2(capsys, [*K_SWEEP, "--out", str(tmp_path / where)])
    assert "error:" in err
    assert (tmp_path / "a-file").read_text() == "not a folder"


def test_no_space_left_is_one_line_exit_2_and_the_resume_gives_the_right_rows(
        tmp_path, capsys, monkeypatch):
    reference = tmp_path / "reference"
    assert cli.main([*K_SWEEP, "--out", str(reference)]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)
    real_append = store.append_rows
    calls = []

    def full_disk(path, rows):
        """The second chunk's write stops half way, as a full disk stops it."""
        calls.append(path)
        if len(calls) == 2:
            text = "".join(json.dumps(r) + "\n" for r in rows)
            with path.open("a") as fh:
                fh.write(text[: len(text) // 2])
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real_append(path, rows)

    monkeypatch.setattr("comparisons.campaign.runner.append_rows", full_disk)
    out = tmp_path / "out"
    err = one_line_exit_2(capsys, [*K_SWEEP, "--out", str(out)])
    assert "No space left on device" in err
    monkeypatch.setattr("comparisons.campaign.runner.append_rows", real_append)
    assert cli.main([*K_SWEEP, "--out", str(out)]) in (cli.EXIT_OK, cli.EXIT_DISAGREE)

    def rows(d):
        return sorted(json.dumps({k: v for k, v in r.items() if "seconds" not in k},
                                 sort_keys=True)
                      for r in campaign.read_results(d / campaign.RESULTS)[0])

    assert rows(out) == rows(reference) and len(rows(out)) == 3
