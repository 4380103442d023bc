"""Real hosts on one machine for cluster tests: network namespaces joined by veth pairs.

``lab_host()`` makes a namespace whose only link is a veth pair to the test's own
(root) namespace, on a /30 of 10.213.0.0/16 that nothing else uses: the root side
is ``.1`` (where the head listens), the namespace side ``.2``. Everything the
tests send stays on that pair. Needs root and ``ip`` (iproute2); ``available()``
says whether this machine can, so tests skip with the reason otherwise.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass


@dataclass(frozen=True)
class LabHost:
    name: str  # the namespace
    host_ip: str  # the root namespace's end (the head's address)
    ip: str  # this host's address

    def command(self, *argv: str) -> list[str]:
        """``argv`` run inside this host."""
        return ["ip", "netns", "exec", self.name, *argv]


def available() -> str | None:
    """None if lab hosts can be made here, else why not."""
    if os.geteuid() != 0:
        return "network namespaces need root"
    if shutil.which("ip") is None:
        return "iproute2's `ip` is not installed"
    probe = f"gcprobe{os.getpid() % 100000}"
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if made.returncode:
        return f"cannot create a network namespace: {made.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    return None


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True)


@contextmanager
def lab_host(index: int = 0) -> Iterator[LabHost]:
    """A namespace host linked to this one; removed (with its processes' links) on exit."""
    tag = f"{os.getpid() % 10000}{index}"
    name, veth = f"gchost{tag}", f"gcv{tag}"
    subnet = (os.getpid() % 60) * 4 + index * 4 % 240  # 10.213.<x>.0/30, per process and host
    a, b = f"10.213.{subnet % 250}.1", f"10.213.{subnet % 250}.2"
    _ip("netns", "add", name)
    try:
        _ip("link", "add", veth, "type", "veth", "peer", "name", f"{veth}p")
        _ip("link", "set", f"{veth}p", "netns", name)
        _ip("addr", "add", f"{a}/30", "dev", veth)
        _ip("link", "set", veth, "up")
        _ip("netns", "exec", name, "ip", "addr", "add", f"{b}/30", "dev", f"{veth}p")
        _ip("netns", "exec", name, "ip", "link", "set", f"{veth}p", "up")
        _ip("netns", "exec", name, "ip", "link", "set", "lo", "up")
        yield LabHost(name, a, b)
    finally:
        subprocess.run(["ip", "link", "del", veth], capture_output=True)
        subprocess.run(["ip", "netns", "del", name], capture_output=True)
