"""Issue 9 item 3: a whole campaign through ``graspcamp run``, wall time per phase.

``campaigns/lfd_food.yaml`` (``--quick``: ``campaigns/quickstart.yaml``) runs end
to end (demonstrations, training, trials, report) as a user runs it: the
``graspcamp`` command in a fresh, temporary ``$GRASPCAMP_HOME``. The phases come
from the store's own timestamps (jobs and trials started_at / finished_at);
trials that need no artifact start while training runs, so phases can overlap.
Floor: lfd_food under 10 minutes on a 2-core machine; goal: under 3 minutes.
"""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from bench.reporting import ratio

ROOT = Path(__file__).resolve().parent.parent


def graspcamp_command() -> list[str]:
    """The installed ``graspcamp`` script beside this Python, else the module."""
    script = Path(sys.executable).with_name("graspcamp")
    if script.is_file():
        return [str(script)]
    return [sys.executable, "-c", "import sys; from orchestrator.cli.main import main; "
            "sys.exit(main())"]


def run_cli(args: list[str], home: Path, timeout: float | None = None
            ) -> tuple[float, float, float, str]:
    """Run ``graspcamp ARGS`` with ``$GRASPCAMP_HOME=home``: (start, end, wall, output tail)."""
    env = {**os.environ, "GRASPCAMP_HOME": str(home)}
    start = time.time()
    t0 = time.perf_counter()
    proc = subprocess.run([*graspcamp_command(), *args], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=timeout, check=False)
    wall = time.perf_counter() - t0
    output = (proc.stdout + proc.stderr).strip()
    if proc.returncode != 0:
        raise RuntimeError(f"graspcamp {' '.join(args)} exited {proc.returncode}: "
                           f"{output[-2000:]}")
    return start, time.time(), wall, output[-2000:]


def _span(conn: sqlite3.Connection, sql: str, *params: Any) -> tuple[float | None, float | None,
                                                                   int]:
    first, last, n = conn.execute(sql, params).fetchone()
    return first, last, n or 0


def phases(db: Path, campaign: str) -> dict[str, tuple[float | None, float | None, int]]:
    """(first start, last finish, count) of each phase, from the store."""
    conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        out = {}
        for kind in ("demonstrations", "fit"):
            out[kind] = _span(conn, "SELECT MIN(j.started_at), MAX(j.finished_at), COUNT(*) "
                                    "FROM jobs j JOIN campaign_jobs c ON c.key = j.key "
                                    "WHERE c.campaign = ? AND j.kind = ?", campaign, kind)
        out["trials"] = _span(conn, "SELECT MIN(started_at), MAX(finished_at), COUNT(*) "
                                    "FROM trials WHERE campaign = ?", campaign)
        return out
    finally:
        conn.close()


def counts(db: Path, campaign: str) -> dict[str, Any]:
    """Trials per state, and the first error of an errored trial (None when none)."""
    conn = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        out: dict[str, Any] = dict(conn.execute(
            "SELECT state, COUNT(*) FROM trials WHERE campaign = ? GROUP BY state",
            (campaign,)).fetchall())
        row = conn.execute("SELECT error FROM trials WHERE campaign = ? AND state = 'errored' "
                           "LIMIT 1", (campaign,)).fetchone()
        out["first_error"] = row[0] if row else None
        return out
    finally:
        conn.close()


def require_all_done(states: dict[str, Any], what: str) -> None:
    """A benchmark whose trials errored measured nothing: refuse it, with the first error."""
    bad = {k: v for k, v in states.items() if k not in ("done", "first_error") and v}
    if bad or not states.get("done"):
        raise RuntimeError(f"{what}: not every trial is done ({bad or 'none done'}); "
                           f"first error: {states.get('first_error')}")


def run(quick: bool) -> dict[str, Any]:
    spec = ROOT / "campaigns" / ("quickstart.yaml" if quick else "lfd_food.yaml")
    name = spec.stem
    with tempfile.TemporaryDirectory(prefix="graspcamp-bench-") as tmp:
        home = Path(tmp)
        start, end, wall, tail = run_cli(["run", str(spec), "--quiet"], home)
        db = home / "graspcamp.sqlite"
        spans = phases(db, name)
        states = counts(db, name)
        require_all_done(states, f"campaigns/{spec.name}")
        reports = sorted(p.name for p in (home / name).glob("report*")) if (home / name).is_dir() \
            else []
    rows: list[dict[str, Any]] = [{"case": "end to end (graspcamp run)", "wall_s": wall}]
    labels = {"demonstrations": "demonstrations", "fit": "training (fits)", "trials": "trials"}
    starts = [s for s, _, _ in spans.values() if s is not None]
    work_start = min(starts) if starts else None
    if work_start is not None:
        rows.append({"case": "start-up (Ray, expansion, store)", "wall_s": work_start - start})
    for kind, (first, last, n) in spans.items():
        if first is not None and last is not None:
            rows.append({"case": labels[kind], "wall_s": last - first, "count": n,
                         "from_s": first - start, "to_s": last - start})
    trial_last = spans["trials"][1]
    if trial_last is not None:
        rows.append({"case": "report and exit", "wall_s": end - trial_last,
                     "from_s": trial_last - start, "to_s": end - start})
    done = states.get("done", 0)
    trial_span = rows[-2]["wall_s"] if trial_last is not None else None
    return {
        "title": f"campaigns/{spec.name} end to end",
        "rows": rows,
        "ratios": [{"metric": "wall_s", "baseline": "end to end (graspcamp run)",
                    "label": "share"}],
        "figures": {"wall_s": wall, "trials_done": done, "trials_errored": states.get("errored", 0),
                    "trials_per_s_in_trial_phase": ratio(done, trial_span)},
        "goals": {"wall_s": "lfd_food: < 180 s (floor < 600 s) on 2 cores"},
        "bound_by": "simulated physics of the trials and demonstrations on 2 cores",
        "notes": [f"reports written: {', '.join(reports) or 'none found'}",
                  "phases come from the store's timestamps and may overlap (trials that need "
                  "no artifact start during training)",
                  f"graspcamp output (tail): {tail.splitlines()[-1] if tail else ''}"],
    }
