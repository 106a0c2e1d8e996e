"""Physics checks of the walking rig (docs/walking_rig.md): weight, momentum, slip, contact, loop.

Standing still on the stopped belt, then 20 gait cycles at 105 steps/min with the mechanical knee
and with the MR damper under the prosthesis controller, through the one-process loop over the
nodes' cores (bit-identical to the executables: test/cli/test_brhl_run_biped.py).
"""

import numpy as np
import pytest

from brhl_ros.checks.biped import standing_check, walking_checks
from brhl_ros.config import load_layers
from brhl_ros.loop.biped_replica import run_biped_loop
from brhl_ros.params.plant import PARAMS, biped_settings, steps_per_period
from brhl_ros.params.schema import with_defaults
from brhl_ros.resources import share_file


def _config():
    return load_layers(share_file("config", "brhl.yaml"))


@pytest.fixture(scope="module")
def passive():
    """20 gait cycles with the mechanical prosthetic knee (--ibl passive)."""
    return run_biped_loop(_config(), 20.0, None)


@pytest.fixture(scope="module")
def damper():
    """20 gait cycles with the MR damper under the damper scheme (--ibl damper)."""
    return run_biped_loop(_config(), 20.0, "damper")


def test_standing_feet_carry_the_robots_weight():
    """Standing, belt stopped, 0 % support: both feet's vertical forces sum to W within 1 %."""
    st = standing_check()
    assert abs(st.error) <= 0.01
    assert st.artificial_share > 0.1 and st.bionic_share > 0.1  # both feet loaded
    assert abs(st.pelvis_drift_m) < 1e-3


def test_walking_keeps_vertical_momentum_balance_every_cycle(passive):
    """Each full cycle after the first: mean(feet Fz + support) equals W within 3 %."""
    w = walking_checks(passive)
    assert w.collapse is None and w.cycles == 18
    assert max(abs(v) for v in w.vertical_balance) <= 0.03


def test_walking_fore_aft_forces_balance_every_cycle(passive):
    """Each full cycle after the first: mean(feet Fx + guide force) is near 0 (< 2 % of W)."""
    w = walking_checks(passive)
    assert max(abs(f) for f in w.fore_aft_balance_n) <= 0.02 * passive.weight_n


def test_the_flat_artificial_foot_does_not_slip(passive):
    """While heel and sole both touch, the artificial foot moves at most 10 mm per stance."""
    w = walking_checks(passive)
    assert len(w.slip_per_stance_m) >= 18
    assert max(w.slip_per_stance_m) <= 0.010


def test_no_sole_sphere_sinks_deeper_than_the_largest_stance_load_on_it(passive, damper):
    """No sole sinks deeper than one contact sphere would under the run's largest foot load.

    A sole sphere is a spring of ``sole_stiffness_n_m`` (the solver's soft contact) and carries
    no more than its whole foot, so no contact is deeper than F_max / k, F_max the run's largest
    force-plate reading of either foot (about 1.65 W, 8 mm at the rig's 736 N; a sink of
    centimetres, the soft-contact failure walking_testbed.md warns of, breaks it), knee passive
    or MR.
    """
    k_n_m = biped_settings(with_defaults(PARAMS, _config()["plant"])).sole_stiffness_n_m
    for trace in (passive, damper):
        largest_n = float(trace.grf[:, :, 1].max())
        assert walking_checks(trace).penetration_max_m <= largest_n / k_n_m


def _loads(trace):
    from brhl_ros.analysis.walking_summary import analyse_walking_run
    from brhl_ros.analysis.walking_trace import walking_run_from_trace

    return analyse_walking_run(walking_run_from_trace(trace), _config()).summary["grf"]


def test_no_foot_loses_contact_inside_a_stance(passive, damper):
    """No stance of either foot falls below 0.02 W between 5 and 90 % of it (raw samples)."""
    for trace in (passive, damper):
        grf = _loads(trace)
        for leg in ("artificial", "bionic"):
            assert grf[leg]["loads"]["stances"] >= 18
            assert grf[leg]["loads"]["contact_losses"] == 0


def test_the_artificial_foot_brakes_then_propels(passive, damper):
    """The healthy-side foot's mean fore-aft force is braking over its first half, then propulsive.

    The sign a person's stance has (Winter: -0.10 then +0.09 W): the centre of mass slows while
    the leg is ahead of it and speeds up after.
    """
    for trace in (passive, damper):
        loads = _loads(trace)["artificial"]["loads"]
        assert loads["fore_aft_first_half_bw"] < 0.0 < loads["fore_aft_second_half_bw"]


def test_the_fourbar_loop_stays_closed_under_stance_loads(passive):
    """The artificial knee's four-bar loop closure error stays below 1e-4 m while walking."""
    assert walking_checks(passive).closure_max_m < 1e-4


def test_the_mr_damper_never_delivers_power(damper):
    """The MR damper's work over every control period is <= 0 up to the solver's tolerance.

    A physics step's work is T (q1 - q0) = T w1 dt (w1: the knee's rate at the end of the step).
    The brake row alone leaves the knee at rest or still moving against its torque (T w1 <= 0);
    what the rest of the solve changes of w1 is one row's velocity correction, at most sqrt(r) =
    3.2e-4 rad/s (r = 1e-7: PyBullet's solverResidualThreshold, which the rigs keep, ends the solve
    once the squares of the rows' last velocity corrections sum below it). With |T| <=
    torque_limit_nm a period of n steps gains at most n T_max sqrt(r) dt; over the run the damper's
    work is negative.
    """
    residual_threshold = 1e-7
    plant = with_defaults(PARAMS, _config()["plant"])
    settings = biped_settings(plant)
    period_s, dt_s = plant["period_s"], settings.physics_dt_s
    n_steps = steps_per_period(period_s, dt_s)
    assert n_steps is not None
    torque_max_nm = settings.knee.mr_damper.torque_limit_nm
    bound_j = n_steps * torque_max_nm * np.sqrt(residual_threshold) * dt_s
    work_j = damper.knee_power_w * period_s  # the actuator's work of each control period
    assert walking_checks(damper).collapse is None
    assert work_j.max() <= bound_j
    assert work_j.sum() < 0.0 and work_j.min() < -period_s  # it does work on the knee


def test_the_walking_loop_is_deterministic():
    """Two runs of the same configuration give identical joint trajectories."""
    a = run_biped_loop(_config(), 1.0, None)
    b = run_biped_loop(_config(), 1.0, None)
    assert np.array_equal(a.position, b.position) and np.array_equal(a.grf, b.grf)


def test_the_checks_command_refuses_an_unknown_rig(capsys):
    """`python -m brhl_ros.checks bogus` exits 2, one line naming the rig and the choices."""
    from brhl_ros.checks.__main__ import main

    assert main(["bogus"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["brhl_ros.checks: error: rig 'bogus' must be hanging or biped"]
