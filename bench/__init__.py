"""graspcamp's benchmarks: ``python -m bench [--quick] [--only NAME]`` (``make bench``).

Every benchmark is a module ``bench/<name>.py`` with ``run(quick: bool) -> dict``.
The harness (``bench/__main__.py``) runs each in its own Python process, in turn,
prints one table per benchmark with ratios against the baselines measured in the
same run, and writes ``bench/out/<name>.json`` and ``bench/out/summary.json``.
``quick`` must keep the whole suite under 3 minutes on 2 cores.

The dict a benchmark returns (every key optional; anything else is kept in the JSON
and shown as a key/value table when there are no rows)::

    {
      "title": "Orchestration overhead, 20k no-op trials",
      "rows": [                                   # one row per measured case
        {"case": "graspcamp", "trials_per_s": 9800.0, "wall_s": 2.04},
        {"case": "bare ray tasks", "trials_per_s": 1300.0, "wall_s": 15.4},
      ],
      "ratios": [                                 # columns the harness adds
        {"metric": "trials_per_s", "baseline": "bare ray tasks"},   # row / baseline row
      ],
      "figures": {"trials_per_s": 9800.0},        # the headline numbers, for BENCHMARKS.md
      "goals": {"trials_per_s": ">= 10000 (floor 1000)"},
      "bound_by": "SQLite group commit",          # what limits the figure
      "notes": ["timings are noisy: 8 engineers share this machine"],
    }

Use :mod:`bench.reporting` for timing (``repeat``, ``summarize``) and the machine
description; raise when something the benchmark needs is missing: the harness
prints the error, goes on with the next benchmark and exits non-zero at the end.
"""

from __future__ import annotations

# Run in this order (the cheap, independent ones first); other bench/*.py modules with a
# run() run after these, alphabetically.
BENCHMARKS = (
    "orchestration",
    "trial_efficiency",
    "sim_speed",
    "hand_speed",
    "policy_inference",
    "mcap_log",
    "campaign",
    "scaling",
    "memory",
)
