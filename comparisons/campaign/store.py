"""A campaign folder on disk: the manifest that pins its spec, and `results.jsonl`, one JSON
line per scenario x solver, appended chunk by chunk (flushed and fsynced after each chunk).

Resuming keeps the chunks already complete, drops a torn last line and any partial chunk, and
never writes a row twice.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections import defaultdict
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import Any

from comparisons.campaign.spec import CampaignSpec
from comparisons.errors import InputError

MANIFEST = "manifest.json"
RESULTS = "results.jsonl"
SCENARIOS = "scenarios.jsonl"
"""One line per scenario of the campaign: its id, the id of the scenario it is a frame
variant of (or null), its inputs as a scenario file holds them, and a checksum
(comparisons/schemas/scenario-line.schema.json)."""


ROW_SCHEMA = "results-row.schema.json"
"""The JSON Schema of a results line, shipped in comparisons/data."""


@cache
def _row_validator() -> Any:
    from importlib.resources import files

    from jsonschema import Draft202012Validator

    schema = json.loads(files("comparisons").joinpath("data", ROW_SCHEMA).read_text())
    return Draft202012Validator(schema)


def row_checksum(row: dict[str, Any]) -> str:
    """`sha256:` and 16 hex digits of the row's canonical JSON, its checksum left out."""
    body = {k: v for k, v in row.items() if k != "checksum"}
    text = json.dumps(body, sort_keys=True, allow_nan=False, ensure_ascii=True)
    return "sha256:" + hashlib.sha256(text.encode("ascii")).hexdigest()[:16]


def decode_row(line: bytes) -> dict[str, Any] | None:
    """The row stored on a results line (its checksum removed), or None when the line is
    damaged: not UTF-8 JSON, not valid by the row schema, or its checksum does not match."""
    try:
        row = json.loads(line.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        return None
    if not _row_validator().is_valid(row) or row["checksum"] != row_checksum(row):
        return None
    return {k: v for k, v in row.items() if k != "checksum"}


def scan_results(path: Path) -> tuple[list[dict[str, Any]], int, bool]:
    """The intact rows of a results file, the number of damaged lines (decode_row; a torn
    last line counts as one) and whether the file is clean (nothing damaged, ends in a newline)."""
    data = path.read_bytes() if path.exists() else b""
    rows, damaged = [], 0
    for line in data.split(b"\n"):
        if not line.strip():
            continue
        row = decode_row(line)
        if row is None:
            damaged += 1
        else:
            rows.append(row)
    return rows, damaged, not damaged and (not data or data.endswith(b"\n"))


def read_results(path: Path) -> tuple[list[dict[str, Any]], bool]:
    """The intact rows of a JSON Lines results file and whether it was clean (scan_results)."""
    rows, _, clean = scan_results(path)
    return rows, clean


def json_lines(rows: Iterable[dict[str, Any]]) -> str:
    """Rows as the JSON Lines text a campaign file holds: each row with its checksum."""
    return "".join(json.dumps({**r, "checksum": row_checksum(r)}, sort_keys=True,
                              allow_nan=False) + "\n" for r in rows)


def append_rows(path: Path, rows: Iterable[dict[str, Any]]) -> None:
    """Append rows as JSON Lines (each with its checksum) in one write, then flush and fsync."""
    text = json_lines(rows)
    with path.open("a", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())


def scenario_lines(ids: Sequence[str], scenarios: Sequence[Any],
                   variant_of: Sequence[str | None]) -> list[dict[str, Any]]:
    """The lines of scenarios.jsonl (without their checksums) for these scenarios: id, the id
    of its base when it is a frame variant, and its inputs (scenario.to_dict) as JSON holds
    them."""
    from comparisons.scenario import to_dict
    from comparisons.schemas import SCHEMA_VERSION

    return [json.loads(json.dumps(
        {"schema_version": SCHEMA_VERSION, "scenario": sid, "variant_of": base,
         "inputs": to_dict(sc)}, allow_nan=False))
        for sid, sc, base in zip(ids, scenarios, variant_of, strict=True)]


def write_scenarios(directory: Path, lines: Sequence[dict[str, Any]]) -> None:
    """Keep the campaign's scenarios.jsonl if it holds exactly these lines (scenario_lines),
    write it (each line with its checksum, atomically) if it is missing or damaged, and refuse
    (InputError) if it holds other scenarios: its rows were judged on those, so a reproducer
    or a resumed chunk of these would not be what the campaign judged."""
    path = directory / SCENARIOS
    try:
        if path.read_bytes() == json_lines(lines).encode("utf-8"):
            return  # the common case, a resume of the same scenarios, without parsing
    except FileNotFoundError:
        pass
    stored = _stored_lines(path)
    if stored is None:
        rewrite_rows(path, lines)
        return
    for n, (was, now) in enumerate(zip(stored, lines, strict=False), start=1):
        if {k: v for k, v in was.items() if k != "checksum"} != now:
            raise InputError(f"{SCENARIOS}:{n}", f"{directory} judged scenario "
                             f"{was['scenario']}, the campaign now makes {now['scenario']} "
                             f"with {'other' if was['inputs'] != now['inputs'] else 'the same'} "
                             "inputs there (the code or a generator changed since); --fresh "
                             "to start over")
    if len(stored) != len(lines):
        raise InputError(SCENARIOS, f"{directory} judged {len(stored)} scenarios, the "
                         f"campaign now makes {len(lines)}; --fresh to start over")


def _stored_lines(path: Path) -> list[dict[str, Any]] | None:
    """The lines of a scenarios.jsonl, or None when it is missing or a line is damaged."""
    try:
        return _scenario_lines(path)
    except (FileNotFoundError, InputError):
        return None


def _scenario_lines(path: Path) -> list[dict[str, Any]]:
    """The lines of a scenarios.jsonl, each checked; InputError naming the first damaged one
    (not JSON, not valid by its schema, or its checksum does not match)."""
    from comparisons.schemas import errors

    out = []
    for n, line in enumerate(path.read_bytes().split(b"\n"), start=1):
        if not line.strip():
            continue
        try:
            data = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
            data = None
        if data is None or errors("scenario-line", data) or \
                data["checksum"] != row_checksum(data):
            raise InputError(f"{SCENARIOS}:{n}", "damaged line (run the campaign again to "
                             "rewrite the file)")
        out.append(data)
    return out


def read_scenarios(directory: Path) -> dict[str, Any]:
    """The campaign's scenarios by id, as stored in scenarios.jsonl: what its rows were judged
    on (reproducers and reports are written from them, not regenerated); InputError naming the
    line when one is damaged."""
    from comparisons.scenario import from_dict

    path = directory / SCENARIOS
    if not path.exists():
        raise InputError("scenarios", f"{path} does not exist (a campaign run writes it)")
    return {data["scenario"]: from_dict(data["inputs"]) for data in _scenario_lines(path)}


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


def resume_rows(path: Path, expected: dict[int, set[tuple[str, str]]]) -> tuple[set[int], int]:
    """Keep the complete chunks of a results file (rewriting it if anything else is there);
    returns them and the number of damaged lines dropped (their chunks run again)."""
    rows, damaged, clean = scan_results(path)
    done = complete_chunks(rows, expected)
    kept = [r for r in rows if r["chunk"] in done]
    if not clean or len(kept) != len(rows):
        rewrite_rows(path, kept)
    return done, damaged


MARKER = ".xcheck-campaign"
"""The file that makes a folder a campaign's: written first, into a new or empty folder only."""
LOCK = ".xcheck-campaign.lock"
HOLDER = ".xcheck-campaign.holder"
"""The lock of a campaign folder (held by the one process running it, released by the kernel
when that process dies) and who holds it (pid, host, start time), for the refusal message."""
OWNED = (MANIFEST, "manifest.tmp", RESULTS, RESULTS + ".tmp", SCENARIOS, SCENARIOS + ".tmp",
         "summary.json", "summary.csv", "report.md", "worst-disagreements.png")
OWNED_TREES = {"reproducers": (".toml",), "figures": (".png", ".json")}
"""What a campaign writes: these files, and files of these suffixes in these sub-folders; all
that `--fresh` removes (with the folders it leaves empty)."""


def prepare_folder(directory: Path) -> None:
    """Make `directory` a campaign folder: create it, or adopt it if empty; refuse (InputError)
    a file, or a non-empty folder without the campaign marker."""
    if directory.exists() and not directory.is_dir():
        raise InputError("out", f"{directory} is a file, not a folder")
    directory.mkdir(parents=True, exist_ok=True)
    marker = directory / MARKER
    if marker.exists():
        return
    if any(directory.iterdir()):
        raise InputError("out", f"{directory} is not empty and not a campaign folder (no "
                         f"{MARKER}); choose a new or empty folder")
    marker.write_text("this folder holds an xcheck campaign\n", encoding="utf-8")


@contextmanager
def campaign_lock(directory: Path) -> Iterator[None]:
    """Hold the folder's lock (re-entrant in this process); InputError naming the holder when
    another process holds it. A lock of a dead process is free: the kernel drops it."""
    from filelock import FileLock, Timeout

    lock = FileLock(directory / LOCK, is_singleton=True)
    holder = directory / HOLDER
    try:
        lock.acquire(timeout=0)
    except Timeout:
        try:
            who = holder.read_text(encoding="utf-8", errors="replace").strip()[:200]
        except OSError:
            who = "another process"
        raise InputError("out", f"{directory} is in use by {who or 'another process'}; wait "
                         "for it to finish, or use another --out") from None
    try:
        if lock.lock_counter == 1:
            import socket
            from datetime import UTC, datetime

            start = datetime.now(UTC).isoformat(timespec="seconds")
            holder.write_text(f"pid {os.getpid()} on {socket.gethostname()} since {start}\n",
                              encoding="utf-8")
        yield
    finally:
        lock.release()


def clear_campaign(directory: Path) -> None:
    """Remove what a campaign wrote into `directory` (to start afresh), nothing else; refuse
    (InputError) a folder that is not a campaign's or one another process is running."""
    if not directory.exists():
        return
    prepare_folder(directory)
    with campaign_lock(directory):
        for name in OWNED:
            (directory / name).unlink(missing_ok=True)
        for tree, suffixes in OWNED_TREES.items():
            root = directory / tree
            if not root.is_dir():
                continue
            for path in sorted(root.rglob("*"), reverse=True):  # files before their folders
                if path.is_file() and not path.is_symlink() and path.suffix in suffixes:
                    path.unlink()
                elif path.is_dir() and not any(path.iterdir()):
                    path.rmdir()
            if not any(root.iterdir()):
                root.rmdir()


def campaign_inputs(spec: CampaignSpec) -> dict[str, str]:
    """Content hash of every file a campaign reads besides its spec: the scenario files of its
    `files` sources and the modules of its `module:function` solvers (their `source`)."""
    from comparisons.campaign.chunks import solver_by_name
    from comparisons.scenario import builtin_names
    from comparisons.solvers.registry import BUILTIN
    from comparisons.versions import file_digest

    named = [p for src in spec.sources if src.kind == "files" for p in src.options.get(
        "paths", ())]
    named += [src.options["scenario"] for src in spec.sources if src.kind == "disperse"
              and isinstance(src.options.get("scenario"), str)]
    paths = [Path(p) for p in named if p not in builtin_names()]
    for name in (spec.truth, *spec.solvers):
        module, colon, _ = name.partition(":")
        source = getattr(solver_by_name(name), "source", None) if colon and \
            module not in BUILTIN else None
        if source:
            paths.append(Path(source))
    return {str(p): file_digest(p) for p in paths}


def _manifest(spec: CampaignSpec) -> dict[str, Any]:
    from comparisons.schemas import SCHEMA_VERSION
    from comparisons.versions import code_version

    return {"schema_version": SCHEMA_VERSION, "spec": spec.to_dict(),
            "inputs": campaign_inputs(spec), "code": code_version()}


def _mismatch(found: Any, wanted: dict[str, Any]) -> tuple[str, str] | None:
    """The field and what differs between a stored manifest and the one this run would write
    (None: the same)."""
    if not isinstance(found, dict) or not isinstance(found.get("spec"), dict):
        return "spec", "holds a different campaign"
    if found["spec"] != wanted["spec"]:
        was, now = found["spec"], wanted["spec"]
        key = next((k for k in sorted(was.keys() | now.keys()) if was.get(k) != now.get(k)),
                   "spec")
        if key == "tolerances":
            return key, (f"was run with tolerances {was.get(key, {})}, this campaign sets "
                         f"{now.get(key, {})}")
        return "spec", f"holds a different campaign (its {key!r} differs)"
    stored = found.get("inputs")
    for path, digest in wanted["inputs"].items():
        if not isinstance(stored, dict) or stored.get(path) != digest:
            return "inputs", f"was computed from another version of {path}"
    code = found.get("code")
    for name, version in wanted["code"].items():
        was = code.get(name) if isinstance(code, dict) else None
        if not isinstance(code, dict) or was != version:
            return "code", f"was computed with {name} {was or '-'}, this is {version or '-'}"
    return None


def check_manifest(directory: Path, spec: CampaignSpec) -> None:
    """Write the manifest (the spec, the content hash of its input files, the code version), or
    refuse (InputError) if the directory holds another campaign, rows computed from other
    inputs or by other code, or rows without a manifest."""
    path = directory / MANIFEST
    wanted = _manifest(spec)
    found = None
    if path.exists():
        try:
            found = json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError):
            found = None  # torn by a kill while it was written: harmless while no result exists
        if found is None and (directory / RESULTS).exists():
            raise InputError("manifest", f"{path} is not valid JSON; start over with --fresh")
    elif (directory / RESULTS).exists():
        raise InputError("manifest", f"{directory} holds results without a manifest; "
                         "start over with --fresh")
    if found is not None:
        problem = _mismatch(found, wanted)
        if problem:
            raise InputError(problem[0], f"{directory} {problem[1]}; use another --out, or "
                             "--fresh to start over")
        return
    from datetime import UTC, datetime

    manifest = {**wanted, "created_utc": datetime.now(UTC).isoformat(timespec="seconds")}
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)


def sort_rows(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows in campaign order, independent of completion order."""
    return sorted(rows, key=lambda r: (r["chunk"], r["scenario"], r["solver"]))
