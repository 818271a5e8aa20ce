"""The hostile-input corpus, built at test time: special files (FIFOs, devices behind links,
link loops, sockets, sparse giants), names that would reach a terminal or a Markdown table
raw, duplicate keys, oversized values, extreme magnitudes and odd encodings.

Like `malformed/expected.json` for the committed corpus, each case says what must happen:
`Refused(field, fragment)` (InputError naming `field`, its message containing `fragment`;
exit 2 with one line) or `ACCEPTED` (loads; `solve` exits 0). `build(case, folder)` writes
the case's file(s) into `folder` and returns the path to give the CLI (str, or bytes for a
file name that is not UTF-8).
"""

from __future__ import annotations

import copy
import json
import os
import socket
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import tomli_w

from comparisons import scenario


@dataclass(frozen=True)
class Refused:
    field: str
    fragment: str


ACCEPTED = None
BASE: dict = scenario.to_dict(scenario.default_scenario())
"""The built-in example as a file's structure (an align, a power with the array, a keep-out)."""
GOOD_TOML = tomli_w.dumps(BASE)

Builder = Callable[[Path], "str | bytes | Path"]


def variant(**changes: object) -> dict:
    """BASE with dotted paths replaced: variant(**{"attitude": {...}, "requirements.0.name": x})."""
    d = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        keys = [int(k) if k.isdigit() else k for k in dotted.split(".")]
        parent = d
        for k in keys[:-1]:
            parent = parent[k]
        parent[keys[-1]] = value
    return d


def write(name: str, content: str | bytes) -> Builder:
    """A file `name` holding `content`."""
    def build(folder: Path) -> Path:
        path = folder / name
        path.write_bytes(content.encode("utf-8", "surrogatepass") if isinstance(content, str)
                         else content)
        return path
    return build


def as_json(name: str, d: dict) -> Builder:
    return write(name, json.dumps(d))


def as_toml(name: str, d: dict) -> Builder:
    return write(name, tomli_w.dumps(d))


def link(name: str, target: str | Callable[[Path], Path]) -> Builder:
    """A symbolic link `name` to `target` (a path, or a builder of the target)."""
    def build(folder: Path) -> Path:
        path = folder / name
        os.symlink(target(folder) if callable(target) else target, path)
        return path
    return build


def fifo(name: str) -> Builder:
    def build(folder: Path) -> Path:
        os.mkfifo(folder / name)
        return folder / name
    return build


def folder_named(name: str) -> Builder:
    def build(folder: Path) -> Path:
        (folder / name).mkdir()
        return folder / name
    return build


def unix_socket(name: str) -> Builder:
    def build(folder: Path) -> Path:
        here = os.getcwd()
        os.chdir(folder)  # a socket path is limited to about 100 bytes: bind a relative one
        try:
            with socket.socket(socket.AF_UNIX) as s:
                s.bind(name)
        finally:
            os.chdir(here)
        return folder / name
    return build


def sparse(name: str, size: int) -> Builder:
    def build(folder: Path) -> Path:
        with open(folder / name, "wb") as fh:
            fh.truncate(size)
        return folder / name
    return build


def chain(name: str, length: int) -> Builder:
    """`name` -> name.1 -> ... -> name.<length> (a good scenario file)."""
    def build(folder: Path) -> Path:
        (folder / f"{name}.{length}").write_text(GOOD_TOML)
        for i in range(length - 1, -1, -1):
            os.symlink(f"{name}.{i + 1}", folder / (f"{name}.{i}" if i else name))
        return folder / name
    return build


def loop(name: str) -> Builder:
    def build(folder: Path) -> Path:
        os.symlink("loop-b.toml", folder / name)
        os.symlink(name, folder / "loop-b.toml")
        return folder / name
    return build


def missing(name: str | bytes) -> Builder:
    def build(folder: Path) -> str | bytes:
        return (os.fsencode(folder) + b"/" + name if isinstance(name, bytes)
                else str(folder / name))
    return build


def raw_name(name: bytes) -> Builder:
    """A good file whose name is bytes that are not UTF-8 (given to the CLI as bytes)."""
    def build(folder: Path) -> bytes:
        path = os.fsencode(folder) + b"/" + name
        with open(path, "wb") as fh:
            fh.write(GOOD_TOML.encode())
        return path
    return build


def via_dot_dot(folder: Path) -> str:
    """A good file named through `sub/..`."""
    (folder / "sub").mkdir()
    (folder / "good.toml").write_text(GOOD_TOML)
    return f"{folder}/sub/../good.toml"


def item(key: str, value: object) -> str:
    """`"key": value` as json.dumps writes it inside an object."""
    return f"{json.dumps(key)}: {json.dumps(value)}"


def duplicate_json(name: str, needle: str, extra: str) -> Builder:
    """The JSON of BASE with `, extra` inserted after the first `needle` (a key given twice)."""
    text = json.dumps(BASE)
    i = text.index(needle) + len(needle)
    return write(name, f"{text[:i]}, {extra}{text[i:]}")


LIMIT = scenario.MAX_FILE_BYTES
GOOD_BYTES = len(GOOD_TOML.encode())
REQS = BASE["requirements"]
SIGMA = BASE["attitude"]["sigma_BN"]
KEEP = {"kind": "keep_out", "body_B": [1.0, 0.0, 0.0], "inertial_N": [0.0, 0.0, 1.0],
        "theta": 0.1}
NAME_ERR = "not allowed"
LINE = {"field": "name", "fragment": NAME_ERR}
"""A name with a character that must not reach a terminal or a Markdown table."""

CASES: dict[str, tuple[Builder, Refused | None]] = {
    # special files: refused at once, never read without bound, never waited on
    "fifo-toml": (fifo("fifo.toml"), Refused("path", "FIFO")),
    "fifo-json": (fifo("fifo.json"), Refused("path", "FIFO")),
    "link-to-fifo": (link("l.toml", lambda f: fifo("f.toml")(f)), Refused("path", "FIFO")),
    "dev-zero-link": (link("zero.toml", "/dev/zero"), Refused("path", "character device")),
    "dev-urandom-link": (link("rand.json", "/dev/urandom"), Refused("path", "character device")),
    "dev-null-link": (link("null.toml", "/dev/null"), Refused("path", "character device")),
    "dev-tty-link": (link("tty.toml", "/dev/tty"), Refused("path", "")),
    "folder": (folder_named("dir.toml"), Refused("path", "folder")),
    "link-to-folder": (link("d.json", lambda f: folder_named("real")(f)),
                       Refused("path", "folder")),
    "symlink-loop": (loop("loop-a.toml"), Refused("path", "symbolic links")),
    "self-link": (link("self.toml", "self.toml"), Refused("path", "symbolic links")),
    "link-chain-60": (chain("c60.toml", 60), Refused("path", "symbolic links")),
    "link-chain-20": (chain("c20.toml", 20), ACCEPTED),
    "dangling-link": (link("gone.toml", "nowhere.toml"), Refused("path", "no such file")),
    "socket": (unix_socket("s.toml"), Refused("path", "")),
    "sparse-10GB": (sparse("big.toml", 10 * 2**30), Refused("path", "larger than the limit")),
    "one-byte-over-limit": (write("over.toml", GOOD_TOML + "#" * (LIMIT - GOOD_BYTES) + "\n"),
                            Refused("path", "larger than the limit")),
    "exactly-the-limit": (write("at.toml", GOOD_TOML + "#" * (LIMIT - GOOD_BYTES - 1) + "\n"),
                          ACCEPTED),
    "txt-link-to-toml": (link("looks.txt", lambda f: write("real.toml", GOOD_TOML)(f)),
                         Refused("path", "end in .toml or .json")),
    "toml-link-to-txt": (link("named.toml", lambda f: write("real.txt", GOOD_TOML)(f)),
                         ACCEPTED),
    "json-link-to-toml-text": (link("named.json", lambda f: write("real.toml", GOOD_TOML)(f)),
                               Refused("file", "malformed JSON")),
    "upper-case-suffix": (write("GOOD.TOML", GOOD_TOML), ACCEPTED),
    "dot-dot-path": (via_dot_dot, ACCEPTED),
    "hidden-dot-toml": (write(".toml", GOOD_TOML), Refused("path", "end in .toml or .json")),
    "empty-path": (lambda f: "", Refused("path", "end in .toml or .json")),
    "name-too-long-for-fs": (missing("x" * 300 + ".toml"), Refused("path", "too long")),
    "missing-with-newline": (missing("a\nb.toml"), Refused("path", "no such file")),
    "missing-with-escape": (missing("\x1b[2Jx.toml"), Refused("path", "no such file")),
    "missing-not-utf8": (missing(b"\xff\xfe.toml"), Refused("path", "no such file")),
    "file-name-not-utf8": (raw_name(b"ok\xff.toml"), ACCEPTED),
    "file-name-with-newline": (write("ok\nname.toml", GOOD_TOML), ACCEPTED),
    # names and notes: nothing reaches a terminal or a table raw
    "name-newline": (as_toml("n.toml", variant(name="a\nb")), Refused(**LINE)),
    "name-carriage-return": (as_toml("n.toml", variant(name="a\rb")), Refused(**LINE)),
    "name-escape-sequence": (as_toml("n.toml", variant(name="\x1b[31mred")), Refused(**LINE)),
    "name-osc-title": (as_json("n.json", variant(name="\x1b]0;owned\x07")), Refused(**LINE)),
    "name-bell": (as_toml("n.toml", variant(name="\x07")), Refused(**LINE)),
    "name-nul": (as_json("n.json", variant(name="a\x00b")), Refused(**LINE)),
    "name-delete": (as_toml("n.toml", variant(name="a\x7f")), Refused(**LINE)),
    "name-tab": (as_toml("n.toml", variant(name="a\tb")), Refused(**LINE)),
    "name-c1-control": (as_toml("n.toml", variant(name="a\x9bb")), Refused(**LINE)),
    "name-lone-high-surrogate": (write("n.json", json.dumps(variant(name="\ud800"))),
                                 Refused(**LINE)),
    "name-lone-low-surrogate": (write("n.json", json.dumps(variant(name="x\udfffy"))),
                                Refused(**LINE)),
    "name-line-separator": (as_toml("n.toml", variant(name="a\u2028b")), Refused(**LINE)),
    "name-paragraph-separator": (as_toml("n.toml", variant(name="a\u2029b")), Refused(**LINE)),
    "name-bidi-override": (as_toml("n.toml", variant(name="\u202eevil")), Refused(**LINE)),
    "name-zero-width-space": (as_toml("n.toml", variant(name="a\u200bb")), Refused(**LINE)),
    "name-pipe": (as_toml("n.toml", variant(name="a|b")), Refused(**LINE)),
    "name-too-long": (as_toml("n.toml", variant(name="x" * 201)), Refused("name", "at most")),
    "name-half-megabyte": (as_json("n.json", variant(name="x" * 500_000)),
                           Refused("name", "at most")),
    "name-emoji": (as_toml("n.toml", variant(name="sun \U0001f31e array")), ACCEPTED),
    "name-arabic": (as_toml("n.toml", variant(name="\u0634\u0645\u0633")), ACCEPTED),
    "name-combining": (as_toml("n.toml", variant(name="e\u0301te\u0301")), ACCEPTED),
    "requirement-name-newline": (as_toml("r.toml", variant(**{"requirements.0.name": "a\nb"})),
                                 Refused("requirements[0].name", NAME_ERR)),
    "requirement-name-surrogate": (write("r.json", json.dumps(
        variant(**{"requirements.1.name": "\udc80"}))), Refused("requirements[1].name", NAME_ERR)),
    "requirement-name-pipe": (as_toml("r.toml", variant(**{"requirements.2.name": "|x|"})),
                              Refused("requirements[2].name", NAME_ERR)),
    "requirement-name-escape": (as_json("r.json", variant(**{"requirements.0.name": "\x1b[A"})),
                                Refused("requirements[0].name", NAME_ERR)),
    "notes-escape-sequence": (as_toml("o.toml", variant(notes="\x1b[2J")),
                              Refused("notes", NAME_ERR)),
    "notes-surrogate": (write("o.json", json.dumps(variant(notes="\ud83d"))),
                        Refused("notes", NAME_ERR)),
    "notes-nul": (as_json("o.json", variant(notes="\x00")), Refused("notes", NAME_ERR)),
    "notes-multiline": (as_toml("o.toml", variant(notes="line one\nline two\tand a tab")),
                        ACCEPTED),
    "kind-newline": (as_toml("k.toml", variant(**{"requirements.0.kind": "align\n"})),
                     Refused("requirements[0].kind", "must be one of")),
    "kind-surrogate": (write("k.json", json.dumps(variant(**{"requirements.0.kind": "\ud800"}))),
                       Refused("requirements[0].kind", "must be one of")),
    "kind-fullwidth": (as_toml("k.toml", variant(**{"requirements.0.kind": "\uff41lign"})),
                       Refused("requirements[0].kind", "must be one of")),
    "kind-megabyte-string": (as_json("k.json", variant(**{"requirements.0.kind": "a" * 900_000})),
                             Refused("requirements[0].kind", "must be one of")),
    "key-newline": (as_toml("key.toml", {**BASE, "evil\nkey": 1}), Refused("evil", "unknown key")),
    "key-surrogate": (write("key.json", json.dumps({**BASE, "\udbff": 1})),
                      Refused("\\udbff", "unknown key")),
    "key-osc-sequence": (as_json("key.json", {**BASE, "\x1b]0;t\x07": 1}),
                         Refused("\\x1b", "unknown key")),
    "key-100k-characters": (as_json("key.json", {**BASE, "k" * 100_000: 1}),
                            Refused("kkkk", "unknown key")),
    # keys given twice
    "json-duplicate-name": (duplicate_json("d.json", item("name", BASE["name"]),
                                           item("name", "other")), Refused("file", "given twice")),
    "json-duplicate-K": (duplicate_json("d.json", item("K", REQS[1]["K"]), item("K", 1.0)),
                         Refused("file", "given twice")),
    "json-duplicate-sigma": (duplicate_json("d.json", item("sigma_BN", SIGMA),
                                            item("sigma_BN", [0.0, 0.0, 0.0])),
                             Refused("file", "given twice")),
    "json-duplicate-angle": (duplicate_json("d.json", item("angle", BASE["array"]["angle"]),
                                            item("angle", 1.0)), Refused("file", "given twice")),
    "json-duplicate-requirements": (duplicate_json("d.json", item("name", BASE["name"]),
                                                   item("requirements", [])),
                                    Refused("file", "given twice")),
    "json-duplicate-kind": (duplicate_json("d.json", item("kind", "align"),
                                           item("kind", "power")), Refused("file", "given twice")),
    "toml-duplicate-key": (write("d.toml", 'name = "a"\n' + GOOD_TOML),
                           Refused("file", "malformed TOML")),
    "toml-duplicate-table": (write("d.toml", GOOD_TOML + '\n[attitude]\nsigma_BN = [0, 0, 0]\n'),
                             Refused("file", "malformed TOML")),
    # sizes: short messages, bounded work
    "body-150000-components": (as_json("v.json", variant(**{"requirements.0.body_B":
                                                            [1.0] * 150_000})),
                               Refused("requirements[0].body_B", "3 numbers")),
    "q-150000-components": (as_json("v.json", variant(attitude={"q_BN": [0.5] * 150_000})),
                            Refused("attitude.q_BN", "4 numbers")),
    "BN-50000-rows": (as_json("v.json", variant(attitude={"BN": [[1.0, 0.0, 0.0]] * 50_000})),
                       Refused("attitude.BN", "3 rows")),
    "sigma-150000-strings": (as_json("v.json", variant(attitude={"sigma_BN": ["x"] * 150_000})),
                             Refused("attitude.sigma_BN", "3 numbers")),
    "requirements-65": (as_json("r.json", variant(requirements=[REQS[0]] + [KEEP] * 64)),
                        Refused("requirements", "at most 64")),
    "requirements-10000": (as_json("r.json", variant(requirements=[KEEP] * 10_000)),
                           Refused("requirements", "at most 64")),
    "json-nested-100000": (write("n.json", "[" * 100_000 + "]" * 100_000),
                           Refused("file", "")),
    "toml-nested-100000": (write("n.toml", "a = " + "[" * 100_000 + "]" * 100_000),
                           Refused("file", "malformed TOML")),
    "K-a-megabyte-of-digits": (write("k.json", json.dumps(BASE).replace(
        item("K", REQS[1]["K"]), '"K": ' + "9" * 900_000)),
                               Refused("file", "malformed JSON")),
    # magnitudes: scaled before normalising
    "q-1e200": (as_toml("q.toml", variant(attitude={"q_BN": [1e200] * 4})), ACCEPTED),
    "q-1e-170": (as_toml("q.toml", variant(attitude={"q_BN": [1e-170] * 4})), ACCEPTED),
    "q-1e308": (as_toml("q.toml", variant(attitude={"q_BN": [1e308] * 4})), ACCEPTED),
    "q-negative-1e300": (as_toml("q.toml", variant(attitude={"q_BN": [-1e300, 2e300, 0, 1e300]})),
                         ACCEPTED),
    "q-mixed-magnitudes": (as_toml("q.toml", variant(attitude={"q_BN": [1e-160, 3e-160, 0, 0]})),
                           ACCEPTED),
    "q-subnormal": (as_toml("q.toml", variant(attitude={"q_BN": [5e-324] * 4})),
                    Refused("attitude.q_BN", "non-zero")),
    "q-zero": (as_toml("q.toml", variant(attitude={"q_BN": [0.0] * 4})),
               Refused("attitude.q_BN", "non-zero")),
    "sigma-1e200": (as_toml("s.toml", variant(attitude={"sigma_BN": [1e200, -1e200, 1e200]})),
                    ACCEPTED),
    "sigma-1e-320": (as_toml("s.toml", variant(attitude={"sigma_BN": [1e-320, 0.0, 0.0]})),
                     ACCEPTED),
    "body-1e308": (as_toml("b.toml", variant(**{"requirements.0.body_B": [0.0, 1e308, 1e308]})),
                   ACCEPTED),
    "body-1e-170": (as_toml("b.toml", variant(**{"requirements.0.body_B": [1e-170, 0.0, 1e-170]})),
                    ACCEPTED),
    "inertial-1e200": (as_toml("b.toml", variant(**{"requirements.1.inertial_N": [1e200, 1e200,
                                                                                   0.0]})),
                       ACCEPTED),
    "body-1e-310": (as_toml("b.toml", variant(**{"requirements.0.body_B": [0.0, 0.0, 1e-310]})),
                    Refused("requirements[0].body_B", "non-zero")),
    "zero-B-1e-200": (as_toml("z.toml", variant(**{"array.zero_B": [1e-200, 0.0, 0.0]})),
                      ACCEPTED),
    "BN-times-1e200": (as_toml("m.toml", variant(attitude={"BN": [[1e200, 0, 0], [0, 1e200, 0],
                                                                  [0, 0, 1e200]]})),
                       Refused("attitude.BN", "rotation matrix")),
    # encodings
    "toml-with-bom": (write("e.toml", "\ufeff" + GOOD_TOML), Refused("file", "malformed TOML")),
    "json-with-bom": (write("e.json", "\ufeff" + json.dumps(BASE)), Refused("file", "malformed")),
    "toml-utf16": (write("e.toml", GOOD_TOML.encode("utf-16")), Refused("path", "UTF-8")),
    "toml-nul-bytes": (write("e.toml", GOOD_TOML.replace("cruise", "cru\x00ise")),
                       Refused("file", "malformed TOML")),
    "json-surrogate-pair-escaped-name": (write("e.json", json.dumps(variant(name="\U0001f31e"))),
                                         ACCEPTED),
    "toml-crlf": (write("e.toml", GOOD_TOML.replace("\n", "\r\n")), ACCEPTED),
}


def build(case: str, folder: Path) -> str | bytes:
    """Write the files of `case` into an empty `folder`; the path to give the CLI."""
    folder.mkdir(parents=True, exist_ok=True)
    path = CASES[case][0](folder)
    return path if isinstance(path, str | bytes) else str(path)
