"""A campaign folder on disk: the manifest that pins its spec, and `results.jsonl`, one JSON
line per scenario x solver, appended chunk by chunk (flushed and fsynced after each chunk).

Resuming keeps the chunks already complete, drops a torn last line and any partial chunk, and
never writes a row twice.
"""

from __future__ import annotations

import json
import os
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from comparisons.campaign.spec import CampaignSpec
from comparisons.errors import InputError

MANIFEST = "manifest.json"
RESULTS = "results.jsonl"


def read_results(path: Path) -> tuple[list[dict[str, Any]], bool]:
    """The rows of a JSON Lines file and whether it was clean (False: a torn or bad line)."""
    if not path.exists():
        return [], True
    rows, clean = [], True
    with path.open("rb") as fh:
        data = fh.read()
    for line in data.split(b"\n"):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            clean = False
            continue
        if isinstance(row, dict) and {"chunk", "scenario", "solver"} <= row.keys():
            rows.append(row)
        else:
            clean = False
    if data and not data.endswith(b"\n"):
        clean = False
    return rows, clean


def append_rows(path: Path, rows: Iterable[dict[str, Any]]) -> None:
    """Append rows as JSON Lines in one write, then flush and fsync."""
    text = "".join(json.dumps(r, sort_keys=True, allow_nan=False) + "\n" for r in rows)
    with path.open("a", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


def rewrite_rows(path: Path, rows: Iterable[dict[str, Any]]) -> None:
    """Replace the file atomically with exactly these rows."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.unlink(missing_ok=True)
    append_rows(tmp, rows)
    os.replace(tmp, path)


def complete_chunks(
    rows: Sequence[dict[str, Any]], expected: dict[int, set[tuple[str, str]]]
) -> set[int]:
    """Chunks whose rows are exactly the expected (scenario, solver) pairs, each once."""
    seen: dict[int, list[tuple[str, str]]] = defaultdict(list)
    for r in rows:
        seen[r["chunk"]].append((r["scenario"], r["solver"]))
    return {
        c
        for c, keys in seen.items()
        if c in expected and len(keys) == len(expected[c]) and set(keys) == expected[c]
    }


def resume_rows(path: Path, expected: dict[int, set[tuple[str, str]]]) -> set[int]:
    """Keep the complete chunks of a results file (rewriting it if anything else is there)."""
    rows, clean = read_results(path)
    done = complete_chunks(rows, expected)
    kept = [r for r in rows if r["chunk"] in done]
    if not clean or len(kept) != len(rows):
        rewrite_rows(path, kept)
    return done


def clear_campaign(directory: Path) -> None:
    """Remove a campaign folder (to start afresh); refuse a folder that is not a campaign's."""
    import shutil

    if not directory.exists():
        return
    if not (directory / MANIFEST).exists() and any(directory.iterdir()):
        raise InputError("out", f"{directory} is not a campaign folder; refusing to clear it")
    shutil.rmtree(directory)


def check_manifest(directory: Path, spec: CampaignSpec) -> None:
    """Write the manifest, or refuse (InputError) if the directory holds another spec."""
    path = directory / MANIFEST
    wanted = spec.to_dict()
    found = None
    if path.exists():
        try:
            found = json.loads(path.read_text())
        except json.JSONDecodeError:
            # torn by a kill while it was written: harmless while no result exists
            if (directory / RESULTS).exists():
                raise InputError("manifest", f"{path} is not valid JSON") from None
    if found is not None:
        if not isinstance(found, dict) or found.get("spec") != wanted:
            raise InputError(
                "spec",
                f"{directory} holds a different campaign; use another --out or delete it",
            )
        return
    from datetime import UTC, datetime

    manifest = {"spec": wanted, "created_utc": datetime.now(UTC).isoformat(timespec="seconds")}
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)


def sort_rows(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows in campaign order, independent of completion order."""
    return sorted(rows, key=lambda r: (r["chunk"], r["scenario"], r["solver"]))
