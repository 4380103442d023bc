"""A real Ray head for cluster tests, as `graspcamp serve --ray-head-port` starts one.

It runs in its own session and is stopped by signal, never with ``ray stop`` (which
would stop every Ray process of the machine, other tests' included).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from orchestrator.run.cluster import node_labels
from tests.orchestrator.service_server import free_port


def live_nodes(address: str, timeout_s: float = 5.0) -> list[Any]:
    """The GCS's live nodes (``GcsNodeInfo``) of the cluster at ``address``."""
    from ray._raylet import GcsClient

    infos = GcsClient(address=address).get_all_node_info(timeout=timeout_s)
    return [i for i in infos.values() if i.state == 0]


def wait_for(predicate: Any, timeout_s: float = 90.0, what: str = "condition") -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.5)


@contextmanager
def ray_head(*, node_ip: str = "127.0.0.1") -> Iterator[str]:
    """A head with our version labels, advertising ``node_ip``; yields ``IP:PORT``.

    Its temp dir is short and its own: Ray's Unix sockets live there (paths <= 107 bytes).
    """
    tmp = Path(tempfile.mkdtemp(prefix="gcray", dir="/tmp"))
    port = free_port()
    cmd = [sys.executable, "-m", "ray.scripts.scripts", "start", "--head", f"--port={port}", "--block",
           "--num-cpus=0", "--include-dashboard=false", "--disable-usage-stats",
           f"--node-ip-address={node_ip}", f"--temp-dir={tmp}", "--labels", node_labels()]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    address = f"{node_ip}:{port}"

    def up() -> bool:
        assert proc.poll() is None, "the Ray head exited"
        try:
            return any(n.is_head_node for n in live_nodes(address, 2.0))
        except Exception:
            return False

    try:
        wait_for(up, what="the Ray head")
        yield address
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
        shutil.rmtree(tmp, ignore_errors=True)
