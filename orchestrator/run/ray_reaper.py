"""Nothing of a local Ray outlives the process that started it, however that process ends.

Ray's ``ray.init(address="local")`` starts GCS, raylet, monitors and two agents
(``ray::DashboardAgent``, ``ray::RuntimeEnvAgent``) as descendants of the
driver. When the driver is killed (``kill -9``, or a SIGTERM that skips Ray's
own shutdown) the raylet dies but the agents, re-parented to init, run on
forever. ``watch(pid)`` starts a tiny reaper in its own session that holds
the read end of a pipe whose write end only the driver has: when the driver
is gone, for any reason, the read returns EOF and the reaper, after a grace
period for Ray's own shutdown, SIGKILLs every process of that Ray it recorded
(matched by pid *and* start time, so a recycled pid is never hit).

Linux only (``/proc``); elsewhere ``watch`` does nothing.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

GRACE_S = 3.0

_REAPER = """
import os, signal, sys, time
signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's business
signal.signal(signal.SIGHUP, signal.SIG_IGN)
targets = [tuple(int(x) for x in t.split(":")) for t in sys.argv[2:]]
while sys.stdin.buffer.read(65536):
    pass  # EOF: the driver is gone
time.sleep(float(sys.argv[1]))
def start(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return int(f.read().rsplit(")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None
for pid, started in targets:
    if start(pid) == started:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
"""


def start_time(pid: int) -> int | None:
    """The process's start time in clock ticks since boot (field 22 of /proc/PID/stat)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return int(stat.rsplit(")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None


def descendants(pid: int) -> list[int]:
    """Every live descendant of ``pid`` (children, their children, ...)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(entry.name))
    out: list[int] = []
    todo = list(children.get(pid, []))
    while todo:
        p = todo.pop()
        out.append(p)
        todo.extend(children.get(p, []))
    return sorted(out)


def _is_ray(pid: int) -> bool:
    """A process of Ray's (its binaries, its Python scripts, or a renamed ``ray::`` worker)."""
    try:
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return False
    return argv[0].startswith(b"ray::") or any(b"/site-packages/ray/" in a for a in argv[:3])


_WATCHED: list[int] = []  # write ends held for the life of this process


def watch(pid: int | None = None) -> subprocess.Popen[bytes] | None:
    """Start the reaper of the Ray processes now descending from ``pid`` (default: this one).

    Call it right after ``ray.init`` started a local Ray. Returns the reaper
    (None where /proc is missing or nothing descends from ``pid``).
    """
    pid = os.getpid() if pid is None else pid
    if not sys.platform.startswith("linux") or not Path("/proc/self/stat").exists():
        return None
    targets = [
        f"{p}:{t}" for p in descendants(pid) if _is_ray(p) and (t := start_time(p)) is not None
    ]
    if not targets:
        return None
    read, write = os.pipe()  # non-inheritable: Ray's processes never hold the write end
    try:
        reaper = subprocess.Popen(
            [sys.executable, "-c", _REAPER, str(GRACE_S), *targets],
            stdin=read,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            close_fds=True,
        )
    finally:
        os.close(read)
    _WATCHED.append(write)
    return reaper
