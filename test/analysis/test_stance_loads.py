"""Each stance's raw loads against hand-built force records (analysis.stance_loads)."""

import numpy as np
import pytest

from brhl_ros.analysis.gait_events import ContactEvents
from brhl_ros.analysis.grf import winter_stance_curves
from brhl_ros.analysis.stance_loads import (
    loads_summary,
    stance_loads,
    winter_stance_loads,
)
from brhl_ros.errors import ParameterError

W_N = 700.0
DT_S = 0.005


def _stance(fz_bw, fx_bw, start_s=1.0):
    """One stance of the given samples (BW) from ``start_s``, at the control period."""
    t = start_s + DT_S * np.arange(len(fz_bw))
    events = ContactEvents((float(t[0]),), (float(t[-1]),))
    return stance_loads(t, np.asarray(fz_bw) * W_N, np.asarray(fx_bw) * W_N, events, W_N)


def test_a_ramp_gives_its_slope_as_loading_rate_and_its_top_as_largest():
    """A linear rise at 2 W/s to 1.2 W, then flat: loading rate 2 W/s, largest 1.2 W."""
    rise = np.arange(0, 121) * DT_S * 2.0  # 0 .. 1.2 W in 0.6 s
    fz = np.concatenate([rise, np.full(100, 1.2), rise[::-1]])
    (s,) = _stance(fz, np.zeros_like(fz))
    assert s.largest_bw == pytest.approx(1.2)
    assert s.loading_rate_bw_s == pytest.approx(2.0, rel=1e-9)
    assert s.peak_rate_bw_s == pytest.approx(2.0, rel=1e-9)
    assert not s.lost_contact


def test_one_sample_below_2_percent_inside_the_stance_is_a_lost_contact():
    """A single control period at 0.01 W at mid-stance counts; the same at 2 % of it does not."""
    fz = np.full(200, 1.0)
    mid = fz.copy()
    mid[100] = 0.01
    edge = fz.copy()
    edge[4] = 0.01  # 2 % of the stance: outside the 5-90 % window
    assert _stance(mid, np.zeros(200))[0].lost_contact
    assert _stance(mid, np.zeros(200))[0].lowest_mid_bw == pytest.approx(0.01)
    assert not _stance(edge, np.zeros(200))[0].lost_contact


def test_braking_then_propulsion_halves_and_impulses():
    """-0.1 W over the first half, +0.2 W over the second: the means and both impulses."""
    n = 200
    fx = np.where(np.arange(n) < n // 2, -0.1, 0.2)
    (s,) = _stance(np.ones(n), fx)
    assert s.fore_aft_first_half_bw == pytest.approx(-0.1)
    assert s.fore_aft_second_half_bw == pytest.approx(0.2)
    duration = (n - 1) * DT_S
    assert s.braking_impulse_bw_s == pytest.approx(-0.1 * duration / 2, rel=0.02)
    assert s.propulsive_impulse_bw_s == pytest.approx(0.2 * duration / 2, rel=0.02)


def test_the_summary_counts_losses_and_names_the_largest_stance():
    """Two stances: the losses counted with their heel strikes, the largest one's start named."""
    a = _stance(np.concatenate([np.ones(50), [0.0], np.ones(50)]), np.zeros(101), 1.0)
    b = _stance(np.full(101, 1.5), np.zeros(101), 3.0)
    summary = loads_summary(a + b)
    assert summary["stances"] == 2 and summary["contact_losses"] == 1
    assert summary["lost_contact_at_s"] == [1.0]
    assert summary["largest_bw"] == pytest.approx(1.5) and summary["largest_at_s"] == 3.0


def test_winters_stance_brakes_then_propels_without_a_loss():
    """Winter's mean stance: no loss, halves -0.10 / +0.09 W, loading rate near 8.8 W/s."""
    summary = loads_summary(winter_stance_loads(winter_stance_curves()))
    assert summary["contact_losses"] == 0
    assert summary["fore_aft_first_half_bw"] == pytest.approx(-0.10, abs=0.01)
    assert summary["fore_aft_second_half_bw"] == pytest.approx(0.09, abs=0.01)
    assert summary["loading_rate_bw_s"] == pytest.approx(8.8, abs=0.2)


def test_a_weight_of_zero_is_refused_with_its_value():
    """body_weight_n 0 is a one-line ParameterError quoting it."""
    with pytest.raises(ParameterError, match=r"body_weight_n \(0.0\) must be > 0 N"):
        stance_loads([0.0, 1.0], [1.0, 1.0], [0.0, 0.0], ContactEvents((0.0,), (1.0,)), 0.0)


def test_a_landing_past_20_percent_in_its_first_sample_is_measured_from_the_sample_before():
    """A first sample in contact past 20 % of the peak: the rate from the sample off the belt.

    Off the belt the force is 0; the first sample in contact is 0.5 W (above 20 % of the 1.0 W
    peak), the next 1.0. The rise through 0.2 W lies between the last sample off the belt and the
    first in contact (at 0.4 of that period), through 0.8 W at 0.6 of the next: 0.6 W over
    1.2 periods, 100 W/s. Without the sample before, the stance gave no rate at all.
    """
    t = DT_S * np.arange(203)
    fz = np.concatenate([[0.0, 0.0], [0.5, 1.0], np.ones(199)])
    events = ContactEvents((float(t[2]),), (float(t[-1]),))
    (s,) = stance_loads(t, fz * W_N, np.zeros_like(fz), events, W_N)
    assert s.loading_rate_bw_s == pytest.approx(0.6 / (1.2 * DT_S), rel=1e-9)
    assert loads_summary([s])["loading_rate_stances"] == 1


def test_only_stances_the_record_holds_whole_count():
    """A heel strike before the record or a toe-off after it (or none) gives no stance."""
    events = ContactEvents((0.5, 1.0, 2.0, 3.0), (0.8, 1.6, 2.7))
    assert events.stances_within(0.6, 2.9) == [(1.0, 1.6), (2.0, 2.7)]
    assert events.stances_within(0.0, 2.5) == [(0.5, 0.8), (1.0, 1.6)]


def test_a_lost_contact_lies_below_the_detectors_toe_off_level():
    """LOSS_BW is below the event detector's toe-off level: a loss the detector does not see."""
    from brhl_ros.analysis.stance_loads import LOSS_BW
    from brhl_ros.models.contact import ContactParams

    assert 0.0 < LOSS_BW < ContactParams().off_fraction
