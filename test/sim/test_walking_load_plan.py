"""The walking reference's load plan and the scheme's stance-knee model, by hand."""

import pytest

from brhl_ros.errors import ConfigError
from brhl_ros.params.ibl_controller import SCHEME_KNEE_MODEL, scheme_knee_model
from brhl_ros.sim.walking_reference import winter_load_share
from brhl_ros.tables import read_winter_table


def _fz(pct: float) -> float:
    t = read_winter_table()
    rows = dict(zip(t.numbers("pct"), t.numbers("vGRF_N_per_kg")))
    return float(rows[pct])


def test_the_load_share_is_winters_two_feet_on_his_own_grid():
    """The share Fz(s) / (Fz(s) + Fz(s + 1/2)) at his 6 % row; 1 alone in stance, 0 in swing."""
    at = _fz(6.0) / (_fz(6.0) + _fz(56.0))
    assert winter_load_share(0.06) == pytest.approx(at, rel=1e-12)
    assert winter_load_share(0.30) == pytest.approx(1.0)
    assert winter_load_share(0.80) == pytest.approx(0.0)
    for s in (0.0, 0.1, 0.45, 0.55, 0.9):  # the two feet's shares sum to one
        assert winter_load_share(s) + winter_load_share(s + 0.5) == pytest.approx(1.0)
    # the first double support as the docstring gives it: 0.06 at the heel strike, 0.5 at 5 %,
    # 0.97 at 12 % (two decimals)
    assert [round(winter_load_share(s), 2) for s in (0.0, 0.05, 0.12)] == [0.06, 0.52, 0.97]


def test_each_scheme_plans_its_own_stance_knee_and_a_given_one_holds_for_all_nodes():
    """Echo on Winter's knee, the rest straight to pre-swing; a configured model wins, alike."""
    assert scheme_knee_model("echo", {}) == "winter"
    assert scheme_knee_model(None, {}) == SCHEME_KNEE_MODEL["passive"] == "preswing"
    assert scheme_knee_model("damper", {"gait_reference": {"bionic_knee_model": "straight"}}) \
        == "straight"
    with pytest.raises(ConfigError, match="bionic_knee_model is set to"):
        scheme_knee_model("echo", {"plant": {"bionic_knee_model": "winter"},
                                   "pid_controller": {"bionic_knee_model": "straight"}})


def test_the_planned_forces_carry_the_weight_and_balance_fore_aft_over_a_cycle():
    """Periodic motion: the cycle means of both feet's planned forces are W and 0; the pace's 0.

    Over one period the body's momentum returns to its start, so the mean vertical force is the
    planned weight (75 kg x 9.81) and the mean fore-aft force is 0; the pelvis's pace offset and
    speed change average to 0 (the belt carries the mean speed).
    """
    import numpy as np

    from brhl_ros.sim.walking_reference import load_walking_reference

    ref = load_walking_reference(105.0)
    ts = np.linspace(0.0, ref.cycle_s, 1001)[:-1]
    forces = np.array([ref.planned_foot_forces(t) for t in ts])  # (t, foot, (Fx, Fz))
    assert forces[:, :, 1].sum(axis=1).mean() == pytest.approx(ref.design.planned_weight_n,
                                                               rel=1e-9)
    assert abs(forces[:, :, 0].sum(axis=1).mean()) < 1e-9 * ref.design.planned_weight_n
    assert (forces[:, :, 1] >= 0.0).all()  # no foot is planned to pull on the belt
    pace = np.array([ref.pace_profile()(t) for t in ts])
    assert np.abs(pace.mean(axis=0)).max() < 1e-12


def test_the_plan_parameters_set_the_weight_support_and_feet_planned_for():
    """plan.* set the design's weight, support share and feet; 0 or absent, the default rig's."""
    from brhl_ros.sim.walking_reference import (
        default_rig_weight_n, design_for, rig_foot_compliance,
    )

    default = design_for({})
    assert default.planned_weight_n == default_rig_weight_n() == pytest.approx(75.0014 * 9.81,
                                                                               abs=1e-3)
    assert default.foot == rig_foot_compliance() and default.planned_support_fraction == 0.0
    assert design_for({"plan.weight_n": 0.0, "plan.sole_stiffness_n_m": 0.0}) == default
    got = design_for({"plan.weight_n": 900.0, "plan.bws_fraction": 0.2,
                      "plan.heel_stiffness_n_m": 40000.0, "plan.sole_stiffness_n_m": 30000.0})
    assert (got.planned_weight_n, got.planned_support_fraction) == (900.0, 0.2)
    assert (got.foot.heel_stiffness_n_m, got.foot.sphere_stiffness_n_m) == (40000.0, 30000.0)


def test_a_supported_softer_footed_rig_is_planned_lower_on_less_load():
    """Support 0.2: the feet are planned to carry 0.8 W; soles at 30 kN/m: the pelvis sits lower.

    The cycle mean of both feet's planned vertical force is the weight on the feet, (1 - 0.2) W.
    Softer spheres sink deeper under the same load (9.8 mm more on the sole alone under W, 0.85
    mm flat), so the planned pelvis is lower on average over the cycle.
    """
    import numpy as np

    from brhl_ros.sim.walking_reference import design_for, load_walking_reference

    base = load_walking_reference(105.0, design=design_for({}))
    soft = load_walking_reference(105.0, design=design_for(
        {"plan.bws_fraction": 0.2, "plan.sole_stiffness_n_m": 30000.0}))
    ts = np.linspace(0.0, base.cycle_s, 401)[:-1]
    forces = np.array([soft.planned_foot_forces(t) for t in ts])
    assert forces[:, :, 1].sum(axis=1).mean() == pytest.approx(
        0.8 * soft.design.planned_weight_n, rel=1e-9)
    hb, hs = base.height_profile(0.0), soft.height_profile(0.0)
    assert np.mean([hb(t)[0] - hs(t)[0] for t in ts]) > 0.0


def test_the_smooth_lift_never_lowers_the_swing_foot_and_slows_the_hip():
    """The smooth lift: the design clearance at least the per-step lift's, less hip acceleration.

    The bump ``max_j dh_j cos^2`` is never below the per-step lift ``dh_i`` it spreads, so the
    swing foot is nowhere lower; the per-step lift's clip (with the 0.12 fade) asked 89 rad/s^2
    of the swing hip, which the PAM knee could not follow (CarriedDesign's docstring): the
    default design asks less.
    """
    from dataclasses import replace

    import numpy as np

    from brhl_ros.sim.walking_reference import design_for, load_walking_reference

    def swing(design):
        ref = load_walking_reference(105.0, design=design)
        ts = np.linspace(0.0, ref.cycle_s, 1200, endpoint=False)
        ph = np.array([ref.phase(t) for t in ts])
        acc = np.array([ref.artificial(t)[2][0] for t in ts])
        return ref.report["design_clearance_min_m"], np.abs(acc[ph > ref.design.toe_off]).max()

    smooth = swing(design_for({}))
    per_step = swing(replace(design_for({}), lift_smoothing=0.0))  # the same swing otherwise
    before = swing(replace(design_for({}), lift_smoothing=0.0, swing_blend_fractions=(0.12, 0.08)))
    assert smooth[0] >= per_step[0] - 1e-9
    assert smooth[1] < before[1]
