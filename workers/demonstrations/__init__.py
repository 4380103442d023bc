"""Learning from demonstration on a worker: collect demonstrations, then fit a policy on them.

- :mod:`~workers.demonstrations.collect`: the simulated teleoperator demonstrates
  prehensile moves in the real sim (seed 000's haptic and non-haptic interfaces).
- :mod:`~workers.demonstrations.demoset`: :class:`DemonstrationSet`, the artifact a
  ``demonstrations`` job writes and a ``fit`` job reads.
- :mod:`~workers.demonstrations.jobs`: the ``demonstrations`` and ``fit`` kinds of
  training job (``workers.training.jobs.run_job`` dispatches to them).
"""
