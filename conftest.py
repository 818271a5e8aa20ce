"""Session set-up for every test directory: the analytic kernels compiled once before xdist's
workers start, and the tests that share a module-scoped fixture kept on one worker."""

from __future__ import annotations

import pytest


def _xdist_controller(config: pytest.Config) -> bool:
    return bool(getattr(config.option, "numprocesses", None)) and not hasattr(config, "workerinput")


def pytest_configure(config: pytest.Config) -> None:
    """With workers (`-n N`), compile (first run) or load the kernels here, once: otherwise
    each worker, and every process a test starts while they compile, compiles the same kernels
    at the same time (about 40 s of CPU each on a fresh clone)."""
    if _xdist_controller(config):
        from comparisons.campaign.worker import load_kernels

        load_kernels()


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Give each test that uses a module-scoped fixture of its own module the xdist group of
    that module (`--dist loadgroup`): such a fixture (a whole campaign, a corpus run through
    the CLI) is then built on one worker, not on both."""
    for item in items:
        info = getattr(item, "_fixtureinfo", None)  # pytest's own record of the fixtures used
        if info is None:
            continue
        module = item.nodeid.split("::", 1)[0]
        if any(d.scope == "module" and d.baseid == module
               for defs in info.name2fixturedefs.values() for d in defs):
            item.add_marker(pytest.mark.xdist_group(module))
