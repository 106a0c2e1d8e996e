r"""Physics checks of the simulated leg, as functions (the tests assert on them) and a report.

``python -m brhl_ros.checks hanging`` prints every number docs/plant.md quotes:

- the compound-pendulum period of the straight leg swinging about the hip, against
  ``T = 2 pi sqrt(I_hip / (m g d))`` computed from the URDF file's own masses, inertias and centres
  of mass (:func:`urdf_hip_pendulum`, which reads the XML and knows nothing of PyBullet);
- the drift of the mechanical energy of that swing over 10 s, relative to its swing energy
  ``m g d (1 - cos a)``;
- the loop-closure error and the knee's agreement with :func:`brhl_ros.models.fourbar.knee_angle`
  while the muscles drive the knee through a gait's range (5 -> 65 -> 5 deg in one gait cycle);
- the knee striking its full-extension stop at about 6 rad/s (impact, rebound, resting on the
  extension bumper), the loop's worst case, with the defaults and with each remedy (bumper, split
  drive torque)
  taken away (:data:`STOP_VARIANTS`);
- the CPU cost of one control cycle (5 physics steps with the muscle model at each, and the
  state read-out).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import ParameterError, UrdfError
from ..models import antagonistic, fourbar
from ..units import G0_M_S2, rad_to_deg
from ..sim.leg_sim import LegSim
from ..sim.settings import SimSettings
from ..sim.urdf_read import read_urdf


@dataclass(frozen=True)
class HipPendulum:
    """The straight leg as a compound pendulum about the hip (from the URDF file)."""

    inertia_kgm2: float  #: about the hip axis
    mass_kg: float
    com_distance_m: float  #: hip to centre of mass
    com_angle_rad: (
        float  #: forward tilt of the hip-COM line from the vertical at zero joint angles
    )
    gravity_m_s2: float = G0_M_S2

    @property
    def period_s(self) -> float:
        """Small-swing period ``T = 2 pi sqrt(I / (m g d))``."""
        return (
            2.0
            * math.pi
            * math.sqrt(
                self.inertia_kgm2 / (self.mass_kg * self.gravity_m_s2 * self.com_distance_m)
            )
        )


def urdf_hip_pendulum(path: str | Path, gravity_m_s2: float = G0_M_S2) -> HipPendulum:
    """Inertia about the hip, mass and COM of every link below the base, at zero joint angles.

    Reads only the URDF text: link frames are the sums of the joint origins (all with rpy 0); the
    inertia about y of a link whose inertial frame is pitched about y is its ``iyy``; parallel axes
    ``I_hip = sum(iyy_i + m_i (x_i^2 + z_i^2))``.

    Raises
    ------
    brhl_ros.errors.UrdfError
        If the file cannot be read, or a joint is rotated or a link's inertia tilted out of the
        sagittal plane, or a link below the base has no inertial.
    """
    urdf = read_urdf(path)
    parent_joint = {j.child: j for j in urdf.joints.values()}

    def link_origin(link: str) -> tuple[float, float]:
        x = z = 0.0
        while link in parent_joint:
            j = parent_joint[link]
            if j.rpy_rad != (0.0, 0.0, 0.0):
                raise UrdfError(
                    f"{path}: joint {j.name} has rpy {j.rpy_rad}: only rpy 0 0 0 is supported"
                )
            x, z = x + j.xyz_m[0], z + j.xyz_m[2]
            link = j.parent
        return x, z

    mass = inertia = mx = mz = 0.0
    for name, link in urdf.links.items():
        if name not in parent_joint:  # the fixed base
            continue
        ine = link.inertial
        if ine is None:
            raise UrdfError(f"{path}: link {name} has no <inertial>")
        roll, _, yaw = ine.rpy_rad
        if roll != 0.0 or yaw != 0.0:
            raise UrdfError(f"{path}: link {name}: inertial rpy must be a pitch only")
        cx, _, cz = ine.xyz_m
        lx, lz = link_origin(name)
        x, z = lx + cx, lz + cz
        m = ine.mass_kg
        mass += m
        mx += m * x
        mz += m * z
        inertia += ine.inertia_kgm2["iyy"] + m * (x * x + z * z)
    if mass <= 0.0:
        raise UrdfError(f"{path}: the links below the base carry no mass")
    return HipPendulum(inertia, mass, math.hypot(mx, mz) / mass, math.atan2(mx, -mz), gravity_m_s2)


def swing(
    sim: LegSim, pendulum: HipPendulum, amplitude_rad: float, duration_s: float
) -> list[float]:
    """Hip angle about the equilibrium at every physics step of a free swing, knee held straight.

    The leg starts at rest ``amplitude_rad`` in front of its equilibrium (hip flexion tilts the leg
    forward; the COM lies ``com_angle_rad`` ahead of the vertical at hip 0).
    """
    sim.hold_drive(0.0)
    eq = -pendulum.com_angle_rad
    sim.reset(hip_rad=eq + amplitude_rad)
    n = int(round(duration_s / sim.settings.physics_dt_s))
    return [sim.step(1).position_rad[0] - eq for _ in range(n)]


def measured_period_s(angles: list[float], dt_s: float) -> float:
    """Mean interval between downward zero crossings (linearly interpolated) of a swing."""
    crossings = []
    for i in range(len(angles) - 1):
        a, b = angles[i], angles[i + 1]
        if a > 0.0 >= b:
            crossings.append((i + a / (a - b)) * dt_s)
    if len(crossings) < 2:
        raise ParameterError(
            f"the swing crossed zero {len(crossings)} times: too short to measure a period"
        )
    return (crossings[-1] - crossings[0]) / (len(crossings) - 1)


def energy_drift(
    sim: LegSim,
    pendulum: HipPendulum,
    amplitude_rad: float = math.radians(5.0),
    duration_s: float = 10.0,
    sample_steps: int = 100,
) -> float:
    """Return the largest |E(t) - E(0)| of a free swing, as a fraction of ``m g d (1 - cos a)``."""
    swing(sim, pendulum, amplitude_rad, 0.0)
    e0 = sim.mechanical_energy_j()
    worst = 0.0
    for _ in range(int(round(duration_s / sim.settings.physics_dt_s / sample_steps))):
        sim.step(sample_steps)
        worst = max(worst, abs(sim.mechanical_energy_j() - e0))
    swing_energy = (
        pendulum.mass_kg
        * pendulum.gravity_m_s2
        * pendulum.com_distance_m
        * (1.0 - math.cos(amplitude_rad))
    )
    return worst / swing_energy


@dataclass(frozen=True)
class SweepResult:
    """Outcome of :func:`knee_sweep`."""

    max_closure_error_m: float
    max_knee_model_error_rad: float  #: |plant knee - fourbar.knee_angle(plant drive angle)|
    knee_min_rad: float
    knee_max_rad: float
    cycles: int
    cpu_s: float  #: thread CPU time spent in LegSim.step (the physics steps and the read-out)


def knee_sweep(
    urdf_path: str | Path,
    settings: SimSettings | None = None,
    knee_lo_rad: float = math.radians(5.0),
    knee_hi_rad: float = math.radians(65.0),
    cycle_s: float = 1.1429,
    period_s: float = 0.005,
) -> SweepResult:
    """Drive the knee by the muscles lo -> hi -> lo (raised cosine) in a gait cycle, hip at 0.

    A PD law on the knee (300 N m/rad, 10 N m s/rad) gives a knee torque, the four-bar ratio turns
    it
    into a drive torque and :func:`brhl_ros.models.antagonistic.inverse_pressures` into pressures;
    the hip is held by a PD torque (400 N m/rad, 20 N m s/rad).
    """
    sim = LegSim(urdf_path, settings)
    try:
        n_steps = int(round(period_s / sim.settings.physics_dt_s))
        sim.reset(0.0, knee_lo_rad)
        closure = knee_err = cpu = 0.0
        lo, hi = math.inf, -math.inf
        w = 2.0 * math.pi / cycle_s
        cycles = int(round(cycle_s / period_s))
        for c in range(cycles):
            t = (c + 1) * period_s
            ref = knee_lo_rad + 0.5 * (knee_hi_rad - knee_lo_rad) * (1.0 - math.cos(w * t))
            rate = 0.5 * (knee_hi_rad - knee_lo_rad) * w * math.sin(w * t)
            st = sim.state
            sim.set_hip_torque(-400.0 * st.position_rad[0] - 20.0 * st.velocity_rad_s[0])
            theta = st.position_rad[1]
            knee_nm = 300.0 * (ref - st.knee_rad) + 10.0 * (rate - st.knee_rate_rad_s)
            cmd = antagonistic.inverse_pressures(
                knee_nm * fourbar.knee_angle_derivative(theta), theta
            )
            sim.set_pressures(cmd.p1_pa, cmd.p2_pa)
            t0 = time.thread_time()
            st = sim.step(n_steps)
            cpu += time.thread_time() - t0
            closure = max(closure, st.closure_error_m)
            knee_err = max(knee_err, abs(st.knee_rad - fourbar.knee_angle(st.position_rad[1])))
            lo, hi = min(lo, st.knee_rad), max(hi, st.knee_rad)
        return SweepResult(closure, knee_err, lo, hi, cycles, cpu)
    finally:
        sim.close()


@dataclass(frozen=True)
class StopResult:
    """Outcome of :func:`extension_stop`."""

    max_closure_error_m: float
    rest_closure_error_m: (
        float  #: largest closure error over the last quarter (resting on the stop)
    )
    knee_min_rad: float
    knee_rest_rad: float  #: knee angle at the end
    impact_rate_rad_s: (
        float  #: fastest extension (most negative knee rate) before the knee first stops
    )
    cycles: int
    cpu_s: float  #: thread CPU time spent in LegSim.step, stepping a control period at a time


def extension_stop(
    urdf_path: str | Path,
    settings: SimSettings | None = None,
    duration_s: float = 0.5,
    period_s: float = 0.005,
    knee_rad: float = math.radians(5.0),
    knee_rate_rad_s: float = -4.5,
    flexor_pa: float = 300e3,
    extensor_pa: float = 400e3,
    hip_rad: float = 0.3,
) -> StopResult:
    """Drive the knee in terminal swing into its full-extension stop.

    The knee starts at ``knee_rad`` extending at ``knee_rate_rad_s``, the extensor's pressure above
    the flexor's drives it into the stop, where it rebounds and comes to rest pressed against it;
    the hip swings freely (the loop's worst case: an impact, then a static load on the stop).

    The defaults strike at about 6 rad/s (Winter's fastest knee extension in terminal swing is
    about 6 rad/s at 86 % of the cycle) and rest with an extension torque of
    ``r (F_flexor - F_extensor)`` at the stop (about -14 N m on the drive with the default joint).
    """

    def run(per_step: bool):
        sim = LegSim(urdf_path, settings)
        try:
            n_steps = int(round(period_s / sim.settings.physics_dt_s))
            sim.reset(hip_rad, knee_rad, knee_rate_rad_s=knee_rate_rad_s)
            sim.set_pressures(flexor_pa, extensor_pa)
            closure = rest = cpu = 0.0
            lo, impact, stopped = math.inf, 0.0, False
            cycles = int(round(duration_s / period_s))
            for c in range(cycles):
                t0 = time.thread_time()
                for _ in range(n_steps if per_step else 1):
                    st = sim.step(1 if per_step else n_steps)
                    closure = max(closure, st.closure_error_m)
                    if c >= cycles - cycles // 4:
                        rest = max(rest, st.closure_error_m)
                    lo = min(lo, st.knee_rad)
                    if not stopped:
                        impact = min(impact, st.knee_rate_rad_s)
                        stopped = st.knee_rate_rad_s >= 0.0
                cpu += time.thread_time() - t0
            return StopResult(closure, rest, lo, st.knee_rad, impact, cycles, cpu)
        finally:
            sim.close()

    # the extremes from a read-out after every physics step; the cost from the plant's own stepping
    # (one read-out per control period) over the same, deterministic, motion
    extremes = run(True)
    return dataclasses.replace(extremes, cpu_s=run(False).cpu_s)


#: The stop with the defaults and with each remedy alone (docs/plant.md compares them).
STOP_VARIANTS = (
    ("default (bumper, split drive torque)", SimSettings()),
    ("bumper, drive torque on fourbar_drive alone", SimSettings(split_drive_torque=False)),
    ("URDF limit only, split drive torque", SimSettings(bumper_stiffness_nm_rad=0.0)),
    (
        "URDF limit only, drive torque alone (the former plant)",
        SimSettings(bumper_stiffness_nm_rad=0.0, split_drive_torque=False),
    ),
    (
        "URDF limit only, drive torque alone, 8 inner iterations",
        SimSettings(bumper_stiffness_nm_rad=0.0, split_drive_torque=False, inner_iterations=8),
    ),
)


def print_hanging_checks() -> None:
    """Print the hanging rig's checks (pendulum, energy, knee sweep, extension stop)."""
    from ..resources import share_file

    urdf = share_file("urdf", "brhl_leg.urdf")
    pend = urdf_hip_pendulum(urdf)
    with LegSim(urdf) as sim:
        angles = swing(sim, pend, math.radians(3.0), 6.0)
        period = measured_period_s(angles, sim.settings.physics_dt_s)
    with LegSim(urdf) as sim:
        drift = energy_drift(sim, pend)
    print(
        f"URDF leg: {pend.mass_kg:.4f} kg, I_hip {pend.inertia_kgm2:.5f} kg m^2, "
        f"hip-COM {pend.com_distance_m:.5f} m"
    )
    print(
        f"pendulum period: expected {pend.period_s:.5f} s, measured {period:.5f} s "
        f"({100.0 * (period / pend.period_s - 1.0):+.3f} %)"
    )
    print(f"energy drift over 10 s (5 deg swing): {100.0 * drift:.4f} % of the swing energy")
    for label, settings in (
        ("default", SimSettings()),
        ("plain PGS", SimSettings(erp=0.2, inner_iterations=1)),
    ):
        r = knee_sweep(urdf, settings)
        label = (
            f"{label} (erp {settings.erp:g}, {settings.solver_iterations} iterations, "
            f"{settings.inner_iterations} inner)"
        )
        print(
            f"knee sweep {rad_to_deg(r.knee_min_rad):.1f}-{rad_to_deg(r.knee_max_rad):.1f} deg, "
            f"{label}: closure max {r.max_closure_error_m:.3g} m, knee vs model max "
            f"{rad_to_deg(r.max_knee_model_error_rad):.2g} deg, "
            f"{1e6 * r.cpu_s / r.cycles:.0f} us CPU per 5-step cycle"
        )
    for label, settings in STOP_VARIANTS:
        r = extension_stop(urdf, settings)
        print(
            f"extension stop, {label}: impact {r.impact_rate_rad_s:.2f} rad/s, closure max "
            f"{r.max_closure_error_m:.3g} m (resting {r.rest_closure_error_m:.2g} m), knee min "
            f"{rad_to_deg(r.knee_min_rad):.3f} deg, rest {rad_to_deg(r.knee_rest_rad):.3f} deg, "
            f"{1e6 * r.cpu_s / r.cycles:.0f} us CPU per 5-step cycle"
        )
