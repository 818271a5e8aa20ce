"""`xcheck cluster` speaks TLS with credentials made at its start, written with its address to
a file only its owner can read: a client without them cannot connect, a campaign with
`--dask FILE` runs on it; no dashboard unless asked (the HTTP listeners Dask always opens
serve nothing); plain TCP only with `--insecure`."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import time
import urllib.error
import urllib.request
from contextlib import contextmanager

import pytest

from comparisons import campaign, cli
from tests.reliability.reliability_helpers import ROOT

pytestmark = pytest.mark.dask
distributed = pytest.importorskip("distributed")


@contextmanager
def cluster(tmp_path, *options):
    address_file = tmp_path / "address"
    proc = subprocess.Popen([sys.executable, "-m", "comparisons.cli", "cluster", "--port", "0",
                             "--workers", "1", "--address-file", str(address_file), *options],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        line = proc.stdout.readline()  # printed once the address file is written
        assert "Dask cluster" in line, proc.communicate()
        yield address_file
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.communicate(timeout=60)


def http_status(url: str) -> int:
    try:
        with urllib.request.urlopen(url, timeout=10) as response:
            return response.status
    except urllib.error.HTTPError as exc:
        return exc.code


def test_the_cluster_needs_its_credentials_and_serves_no_dashboard(tmp_path, capsys):
    with cluster(tmp_path) as address_file:
        assert stat.S_IMODE(address_file.stat().st_mode) == 0o600
        address, security = campaign.scheduler_of(str(address_file))
        assert address.startswith("tls://127.0.0.1:") and security is not None
        with pytest.raises(OSError):  # no certificate: refused
            distributed.Client(address.replace("tls://", "tcp://"), timeout="3s")
        with pytest.raises((OSError, TypeError, ValueError)):
            distributed.Client(address, timeout="3s")
        with distributed.Client(address, security=security, timeout="10s") as client:
            info = client.scheduler_info()
            assert len(info["workers"]) == 1
            port = info["services"]["dashboard"]
        for path in ("/", "/status", "/health", "/metrics", "/info/main/workers.html"):
            assert http_status(f"http://127.0.0.1:{port}{path}") == 404, path
        reference = tmp_path / "reference"
        small = ["campaign", "--k-sweep", "0.2", "0.1", "-0.3", "2", "--truth", "sampling",
                 "--quiet"]
        assert cli.main([*small, "--workers", "0", "--out", str(reference)]) in (0, 1)
        on_cluster = tmp_path / "on-cluster"
        assert cli.main([*small, "--dask", str(address_file), "--out", str(on_cluster)]) in (0, 1)

        def rows(d):
            return campaign.sort_rows({k: v for k, v in r.items() if "seconds" not in k}
                                      for r in campaign.read_results(d / campaign.RESULTS)[0])

        assert rows(on_cluster) == rows(reference)
    assert not address_file.exists()


def test_insecure_is_plain_tcp_and_a_tls_address_without_its_file_is_refused(tmp_path, capsys):
    with cluster(tmp_path, "--insecure") as address_file:
        address, security = campaign.scheduler_of(str(address_file))
        assert address.startswith("tcp://127.0.0.1:") and security is None
    code = cli.main(["campaign", "--k-sweep", "0.2", "0.1", "-0.3", "2", "--quiet", "--dask",
                     "tls://127.0.0.1:1", "--out", str(tmp_path / "x")])
    assert code == cli.EXIT_INPUT and "address file" in capsys.readouterr().err


def test_the_dashboard_only_when_asked(tmp_path):
    with cluster(tmp_path, "--dashboard") as address_file:
        address, security = campaign.scheduler_of(str(address_file))
        with distributed.Client(address, security=security, timeout="10s") as client:
            port = client.scheduler_info()["services"]["dashboard"]
        deadline = time.monotonic() + 60
        while http_status(f"http://127.0.0.1:{port}/health") != 200:
            assert time.monotonic() < deadline
            time.sleep(0.5)
