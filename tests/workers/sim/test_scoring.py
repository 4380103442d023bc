"""Table II's quality scale from the bruising dose: what the eye cannot see is no damage."""

from __future__ import annotations

import pytest

from workers.sim.catalog import get_object
from workers.sim.monitor import MonitorRecord
from workers.sim.scoring import VISIBLE_DOSE, quality_score


def test_a_dose_too_small_to_see_leaves_no_visible_modification() -> None:
    """Physical fact: a fingertip tapping a tomato's skin for a few milliseconds as the hand
    closes (measured ~0.002 tolerances of dose) leaves no mark an operator finds, while a
    held squeeze does. Margin: up to 5% of the tolerance scores 4 exactly; 0.34 tolerances
    score 3 (small marks, within 0.01), and quality falls monotonically beyond."""
    tomato = get_object("beef_tomato")
    tol = tomato.bruise_tolerance

    def q(dose_tol: float) -> float:
        return quality_score(MonitorRecord(damage=dose_tol * tol), tomato)

    assert q(0.0) == 4.0 and q(0.002) == 4.0 and q(VISIBLE_DOSE) == 4.0
    assert q(VISIBLE_DOSE + 0.01) < 4.0
    assert q(VISIBLE_DOSE + 0.29) == pytest.approx(3.0, abs=0.01)
    doses = [0.1, 0.3, 0.7, 1.5, 3.0]
    scores = [q(d) for d in doses]
    assert scores == sorted(scores, reverse=True) and scores[-1] < 1.0
    # rigid objects never bruise
    assert quality_score(MonitorRecord(damage=10.0), get_object("coin")) == 4.0
