"""The `q_window` metric: the mean overtopping discharge of a time window, from the overtopping probe's
cumulative volume (the q of an irregular sea, whose waves the regular-wave metrics cannot count)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from sphframe.errors import ExperimentError
from sphframe.interfaces import MetricUnavailable
from sphframe.studies.sweep import build_metrics


@dataclass
class _Probe:
    name: str
    t: np.ndarray
    volume: np.ndarray
    type: str = "overtopping"
    columns: list = field(default_factory=lambda: ["cumulative_volume"])

    def column(self, name):
        assert name == "cumulative_volume"
        return self.volume


@dataclass
class _Run:
    probes: dict
    memo: dict = field(default_factory=dict)


def _run():
    """A synthetic record: nothing until 10 s, then 0.002 m^3/m per second with 5 s bursts, to 100 s."""
    t = np.linspace(0.0, 100.0, 10001)
    rate = np.where((t > 10.0) & ((t // 5) % 2 == 0), 0.004, 0.0)  # on half the time: 0.002 on average
    v = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    return _Run({"ov": _Probe("ov", t, v)}), t, v


def test_the_mean_discharge_of_the_window_is_the_volume_it_gained_over_its_length():
    run, t, v = _run()
    (q,) = build_metrics([{"type": "q_window", "t_start": 20.0}])
    assert q.compute(run) == pytest.approx((v[-1] - np.interp(20.0, t, v)) / 80.0)
    assert q.compute(run) == pytest.approx(0.002, rel=0.02)
    (q2,) = build_metrics([{"type": "q_window", "t_start": 20.0, "t_end": 40.0, "probe": "ov"}])
    assert q2.compute(run) == pytest.approx(0.002, rel=1e-3)  # two whole on/off cycles


@pytest.mark.parametrize("window, words", [({"t_start": 20.0, "t_end": 150.0}, "not inside the record"),
                                           ({"t_start": 50.0, "t_end": 40.0}, "not inside the record")])
def test_a_window_outside_the_record_is_refused_with_its_reason(window, words):
    run, _, _ = _run()
    (q,) = build_metrics([{"type": "q_window", **window}])
    with pytest.raises(MetricUnavailable, match=words):
        q.compute(run)


def test_the_window_start_is_required_and_checked():
    with pytest.raises(ExperimentError, match="t_start"):
        build_metrics([{"type": "q_window"}])
    with pytest.raises(ExperimentError, match="t_start"):
        build_metrics([{"type": "q_window", "t_start": -1.0}])
