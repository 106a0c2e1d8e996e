r"""The walking rig's reference: the pelvis carried at a constant speed over rolling stance feet.

**Why.** On this rig the pelvis is guided (pitch locked, no list or rotation), and Winter's
sagittal angles were measured on a person whose pelvis tilts, lists and rotates. Played on the rig,
they move the hip over a rigidly rolling stance foot at speeds that differ from phase to phase and
from leg to leg (:func:`hip_speed_profile`, m/s, measured on the rig's kinematics with Winter's
angles, the artificial foot kept flat in foot-flat and the bionic knee straight):

=================================  =========  =========  =========  =========  ==========
phase of the cycle                 0-4 %      8-12 %     20-32 %    40-46 %    54-58 %
=================================  =========  =========  =========  =========  ==========
artificial stance (0-62 %)         1.96-2.38  1.31-1.62  0.52-0.66  0.84-1.25  2.44-5.38
bionic stance (50-100 %)           .          .          .          .          0.40-0.58
=================================  =========  =========  =========  =========  ==========

so in double support the two legs asked for pelvis speeds 1-5 m/s apart and in mid-stance the
stance leg braked the 39 kg rig from about 1.1 to 0.5 m/s: the artificial knee's muscles saturated
(extensor at its 600 kPa limit, the knee 10 deg behind its reference) and the knee tracked to 6.0
deg RMS. A person's pelvis moves forward at a nearly constant speed.

**What.** The pelvis moves at ``v(s) = v_0 (1 + m \cos 4 \pi s)`` over every stance foot, which
rolls on its rigid sole polygon (heel pad flush, :func:`~brhl_ros.sim.biped_geometry.sole_points`)
without slipping; ``v_0`` follows from the design step length at the cadence, ``v_0 = L_{step}
f_{step}`` (:attr:`CarriedDesign.step_length_m`), ``m`` is 0 by default. The artificial knee keeps
Winter's angle (the tracked quantity); the bionic knee is modelled as straight until its pre-swing
and Winter's knee (half a cycle later) from there, raised-cosine window 0.30-0.45 of its own cycle
(a passive knee breaks as its load leaves it). Per grid phase ``s`` (600 per cycle) the joint
angles are solved from the rolling constraints (``x`` rate: ``d/dt (x_{hip} - x_{pivot}) = v`` with
the pivot the foot's lowest sole vertex, :class:`PlanarLegs`):

======================  ==========================  ===============================================
window (design events)  stance legs                 solved
======================  ==========================  ===============================================
0 .. s_to - 0.5 (DS1)   artificial heel rocker,     bionic hip: x rate; pelvis height = bionic
                        bionic trailing             depth; artificial hip and ankle: x rate and
                                                    depth = height + loading overlap
s_to - 0.5 .. 0.5       artificial single support   artificial hip: x rate with the foot flat; the
                                                    heel rises (ankle from the x rate, pivot on the
                                                    forefoot) where the flat foot's ankle would
                                                    leave its design range
0.5 .. s_to (DS2)       bionic heel rocker,         bionic hip: x rate (its heel reaches the ground
                        artificial trailing         at 0.5); height = bionic depth; artificial hip
                                                    and ankle: x rate, depth = height + trailing
                                                    overlap
s_to .. 1               bionic single support       bionic hip: x rate; height = bionic depth
======================  ==========================  ===============================================

The artificial heel strike at 0 keeps Winter's ankle and solves the hip for heel contact at the
height the bionic leg sets (Winter's hip there forced a forefoot landing: the straight bionic leg
holds the pelvis 2 cm higher than his heel reaches). The loop (height at 0.5 -> bionic heel strike
-> bionic stance -> height at 1 -> artificial heel strike -> artificial stance -> height at 0.5) is
closed by fixed-point iteration on the height at 0.5 (4 iterations to 1e-7 m). Then, in order:

1. **Swings.** The artificial stance-end difference from Winter's angles fades out over the first
   ``swing_blend_fractions[0]`` of the cycle after toe-off, the next heel strike's difference fades
   in over the last ``swing_blend_fractions[1]`` (smoothstep each), Winter's swing is kept between
   (a cubic Hermite over the whole swing brought the heel down at 83-89 % of the cycle in the
   closed loop, slip 59-72 mm); the bionic swing is a cubic Hermite blend of its hip from toe-off
   to heel strike.
2. **Swing dorsiflexion**: the artificial ankle gets ``swing_dorsiflexion_rad`` more than Winter's
   over 0.66-0.96 of the cycle (raised-cosine ramps 0.08): without it the rig fell into a crouch.
3. **Terminal-swing clearance**: from 0.80 of each leg's cycle, wherever the foot's lowest point
   (heel pad uncompressed) would pass closer than ``c(s)`` above the ground the construction
   implies, hip flexion is added until it does not (the leg is ahead of the hip there, so flexion
   lifts the foot); ``c(s)`` ramps to 0 from 0.97 of the cycle to the heel strike. The bionic knee
   is taken as extended there (its stop; the conservative case).
4. **Smoothing**: a ``harmonics``-term Fourier series of each angle and of the height (periodic,
   analytic rates and accelerations; RMS change 0.17 / 0.45 / 0.21 deg on the artificial hip, ankle
   and bionic hip).

The output ankle is kept 1 deg inside the ankle's range by a smooth saturation (:func:`soft_clip`):
on its rigid limit the servo would fight the compliant sole. The construction's pelvis height is
the height the rig's vertical guidance pulls towards (:meth:`WalkingReference.height_profile`).

The straight bionic stance limits the speed: with the hip's -10 deg extension limit and no pelvic
rotation a straight leg on a static foot travels about 0.34 m from its heel strike to -10 deg, and
carrying at a constant speed is feasible up to about 0.85 m/s at 105 steps/min (a scan of ``v_0``,
counting the grid steps where a hip reaches its margin, i.e. the x rate is not met: 0.75 m/s 116,
0.80 100, 0.85 86, 0.90 68 with the artificial hip down to -8.0 deg, 0.95 103 and the artificial
hip at its margin, 1.0 207 and 63 dropped depth constraints). Winter's speed at that cadence is
about 1.3 m/s. ``v_0`` is also the belt speed at which the stance feet are designed not to slip:
the rig's default belt speed (:func:`default_belt_speed_m_s`).
"""

from __future__ import annotations

import math
from pathlib import Path
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from ..errors import ParameterError
from ..models.gait import GaitReference, fit_fourier
from ..models.foot_compliance import FootCompliance
from ..models.leg import REFERENCE_LEG
from ..units import G0_M_S2
from ..tables import read_winter_table
from .walking_kinematics import PlanarLegs, lowest_point

#: The bionic knee during its stance, for the kinematics: ``preswing`` = straight until its
#: pre-swing, then Winter's knee (a passive or damped knee that breaks as its load leaves it);
#: ``winter`` = Winter's knee half a cycle later throughout (a knee that tracks the artificial
#: one); ``straight`` = 0 throughout.
#: The bionic knee angles the reference can plan the stances for (:class:`CarriedDesign`).
BIONIC_KNEE_MODELS = ("preswing", "winter", "straight")
#: Gait phase at the rig's t = 0: the artificial leg's mid-stance, the pose in which the rig can
#: stand on one foot.
START_PHASE = 0.25
#: Samples per cycle of the tabulated pelvis height (:meth:`WalkingReference.height_profile`).
HEIGHT_TABLE_SAMPLES = 2000
#: The design speed 0.85 m/s at 105 steps/min as a step length (m): ``v_0 = L f_step``.
DESIGN_STEP_LENGTH_M = 0.85 * 60.0 / 105.0


#: How the pelvis' forward speed varies over the cycle: ``winter`` = so that the rig's centre of
#: mass accelerates as the fore-aft ground forces of Winter's gait ask; ``cosine`` = ``v_0 (1 + m
#: cos 4 pi s)`` (``speed_modulation`` m).
PACES = ("winter", "cosine")


def rig_foot_compliance() -> FootCompliance:
    """Return the walking rig's default feet as a static compliance (its heel pads, sole spheres).

    From :class:`~brhl_ros.sim.biped_geometry.BipedGeometry` (the pad's protrusion) and
    :class:`~brhl_ros.sim.biped_settings.BipedSettings` (the pad's spring, the spheres' stiffness).
    """
    from .biped_geometry import BipedGeometry
    from .biped_settings import BipedSettings

    g, st = BipedGeometry(), BipedSettings()
    return FootCompliance(
        heel_protrusion_m=g.heel_pad_protrusion_m,
        heel_stiffness_n_m=st.heel_stiffness_n_m,
        heel_hardening_n_m3=st.heel_hardening_n_m3,
        sphere_stiffness_n_m=st.sole_stiffness_n_m,
    )


def winter_load_share(phase: float, table=None) -> float:
    r"""Return the artificial foot's share of both feet's vertical force in Winter's gait.

    .. math:: w(s) = \frac{F_z(s)}{F_z(s) + F_z(s + 1/2)}

    with ``F_z`` Winter's vertical ground reaction force (normal cadence, interpolated on his 2 %
    grid; the other foot half a cycle later): 1 in the artificial single support, 0 in the bionic
    one, from 0.06 at the heel strike through 0.52 at 5 % to 0.97 at 12 % in the first double
    support (and back in the second).
    """
    t = read_winter_table() if table is None else table
    pct = np.asarray(t.numbers("pct"), dtype=float) / 100.0
    fz = np.asarray(t.numbers("vGRF_N_per_kg"), dtype=float)
    keep = pct < 1.0  # one cycle: the 100 % row is the next cycle's 0 %
    pct, fz = pct[keep], fz[keep]
    a = float(np.interp(phase % 1.0, pct, fz, period=1.0))
    b = float(np.interp((phase + 0.5) % 1.0, pct, fz, period=1.0))
    return a / (a + b) if a + b > 0.0 else 0.5


def flat_window(
    phase: float, start: float, end: float, ramp: float
) -> tuple[float, float]:
    """Return the smooth window ``w(s)`` in [0, 1] over ``[start, end]`` and ``dw/ds``.

    ``w`` is 1 inside ``[start + ramp, end - ramp]`` and falls to 0 with a raised cosine over each
    ramp.
    """
    s = phase % 1.0
    if s <= start or s >= end:
        return 0.0, 0.0
    if s < start + ramp:
        x = (s - start) / ramp
        return 0.5 - 0.5 * math.cos(math.pi * x), 0.5 * math.pi / ramp * math.sin(math.pi * x)
    if s > end - ramp:
        x = (end - s) / ramp
        return 0.5 - 0.5 * math.cos(math.pi * x), -0.5 * math.pi / ramp * math.sin(math.pi * x)
    return 1.0, 0.0


def soft_clip(x: float, lo: float, hi: float, width: float) -> tuple[float, float]:
    r"""Return ``x`` saturated smoothly into ``(lo, hi)`` and the slope ``dy/dx`` in [0, 1].

    .. math:: y = x + s(lo - x) - s(x - hi), \qquad s(u) = w \ln(1 + e^{u / w})

    (a softplus of width ``w``): ``y`` differs from ``x`` by at most ``w e^{-d/w}`` at a distance
    ``d`` from both bounds and tends to the bound beyond it.
    """

    def softplus(u: float) -> float:
        z = u / width
        return width * (z + math.log1p(math.exp(-z))) if z > 0 else width * math.log1p(math.exp(z))

    def sigmoid(u: float) -> float:
        z = u / width
        return 1.0 / (1.0 + math.exp(-z)) if z > -700 else 0.0

    return x + softplus(lo - x) - softplus(x - hi), 1.0 - sigmoid(lo - x) - sigmoid(x - hi)


def _hermite(
    z0: float, slope0: float, z1: float, slope1: float, steps: int
) -> np.ndarray:
    """Return the cubic Hermite from ``(z0, slope0)`` to ``(z1, slope1)`` on ``steps + 1`` points.

    Slopes per grid step (the values at both ends are ``z0`` and ``z1``).
    """
    u = np.linspace(0.0, 1.0, steps + 1)
    m0, m1 = slope0 * steps, slope1 * steps
    return (
        (2 * u**3 - 3 * u**2 + 1) * z0 + (u**3 - 2 * u**2 + u) * m0
        + (-2 * u**3 + 3 * u**2) * z1 + (u**3 - u**2) * m1
    )


def _quintic(
    start: tuple[float, float, float], end: tuple[float, float, float], steps: int
) -> np.ndarray:
    """Return the quintic Hermite joining value, slope and curvature at both ends.

    ``start`` / ``end`` = (value, slope per grid step, curvature per grid step squared); the
    curve has ``steps + 1`` points and is continuous to the second derivative at both joins.
    """
    u = np.linspace(0.0, 1.0, steps + 1)
    u2, u3, u4, u5 = u * u, u**3, u**4, u**5
    (z0, d0, c0), (z1, d1, c1) = start, end
    m0, m1, a0, a1 = d0 * steps, d1 * steps, c0 * steps * steps, c1 * steps * steps
    return (
        (1 - 10 * u3 + 15 * u4 - 6 * u5) * z0 + (u - 6 * u3 + 8 * u4 - 3 * u5) * m0
        + (0.5 * u2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5) * a0 + (0.5 * u3 - u4 + 0.5 * u5) * a1
        + (-4 * u3 + 7 * u4 - 3 * u5) * m1 + (10 * u3 - 15 * u4 + 6 * u5) * z1
    )


def _ends(z: np.ndarray, i: int, side: int, span: int = 3) -> tuple[float, float, float]:
    """Return value, slope and curvature of the grid ``z`` at ``i`` from one side (-1 or +1).

    Slope and curvature are fitted by least squares to the ``span + 2`` points on that side (a
    quadratic), which steadies them against the solver's last digits.
    """
    n = len(z)
    k = np.arange(0, span + 2) * side
    y = np.array([z[(i + int(j)) % n] for j in k])
    c2, c1, c0 = np.polyfit(k.astype(float), y, 2)
    return float(z[i % n]), float(c1), float(2.0 * c2)


def _newton2(
    residual: Callable[[np.ndarray], np.ndarray], x: np.ndarray, max_step: float
) -> np.ndarray:
    """Return ``x`` after damped Newton steps on a two-unknown ``residual`` (at most 30).

    The Jacobian by central differences (1e-7); each step is cut to at most ``max_step`` per
    unknown; it stops at a residual below 1e-10 or a singular Jacobian.
    """
    for _ in range(30):
        r = residual(x)
        if np.max(np.abs(r)) < 1e-10:
            break
        jac = np.zeros((2, 2))
        for c in range(2):
            e = np.zeros(2)
            e[c] = 1e-7
            jac[:, c] = (residual(x + e) - residual(x - e)) / 2e-7
        try:
            dx = np.linalg.solve(jac, r)
        except np.linalg.LinAlgError:
            break
        size = float(np.max(np.abs(dx)))
        if size > max_step:
            dx *= max_step / size
        x = x - dx
    return x


def _smoothstep(u: float) -> float:
    """Return ``3 u^2 - 2 u^3`` of ``u`` clipped to [0, 1]."""
    u = min(max(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


@dataclass(frozen=True)
class CarriedDesign:
    r"""The carried reference's design (module docstring); every value measured on the rig.

    Attributes
    ----------
    step_length_m
        Pelvis travel per step; ``v_0 = L f_{step}`` (0.486 m = 0.85 m/s at 105 steps/min: the
        straight bionic stance's kinematic budget, module docstring).
    speed_modulation
        ``m`` of ``v_0 (1 + m \cos 4 \pi s)`` (faster in double support for ``m > 0``); a
        person's pelvis varies by a few per cent; 0.
    pace
        :data:`PACES`: ``winter`` modulates the pelvis's fore-aft speed by Winter's fore-aft
        force of both feet (braking slows it in double support, propulsion speeds it up), as the
        fore-aft guide's set point then follows (:meth:`WalkingReference.pace_profile`);
        ``cosine`` by ``speed_modulation``.
    toe_off
        Design toe-off of both legs (fraction of their cycle): 0.60, not Winter's 0.62. The
        trailing leg without an ankle push-off cannot carry its share of Winter's load to 62 %:
        with 0.62 its load left it early and the artificial leg's first peak was 1.70 BW (passive
        knee, 8 cycles), with 0.60 1.55 BW, with 0.58 1.41 BW but the bionic first peak 1.81 BW.
    foot_flat, heel_rise
        Where the artificial foot comes flat after its heel rocker and where its heel rises
        (fractions of its cycle). 0.21 (Winter's foot flat is at about 8 %): over 0.08 the pelvis
        fell onto the flat foot (first peak 1.8 BW); 0.12 gave 1.83, 0.24 2.06 (with the swing
        of before the hip's smooth fade-out and lift, below, where 0.18 was best). Once the
        artificial knee tracks its swing it lands later (heel strike at 99.1 % of the cycle, not
        98.2 %); 0.21 then brings the artificial foot's largest stance back from 1.75 to 1.61 BW
        (passive, 20 cycles) and leaves the knee 1.85 deg RMS.
    planned_weight_n, planned_carriage_mass_kg
        The weight the plan shares between the feet (Winter's share, :func:`winter_load_share`;
        by default the default rig's, :func:`default_rig_weight_n`; a run's is its rig's,
        :func:`design_for`) and the guide carriage's mass left out of the legs' chains.
    planned_support_fraction
        The share of the weight the slider's body-weight support carries (the plant's
        ``biped.bws_fraction``): the feet are planned to carry the rest.
    foot
        The feet's static compliance (:func:`rig_foot_compliance`): each stance foot is planned
        that far below the belt under its planned load, so the loaded rig is at the planned height.
    contact_tolerance_m
        A sole vertex within this of the lowest touches (the foot's contact, :meth:`contact`).
    bionic_knee_model
        :data:`BIONIC_KNEE_MODELS`.
    bionic_preswing_window
        The ``preswing`` model's raised-cosine window over the bionic leg's own cycle.
    hip_margin_rad, ankle_margin_rad
        How far the solved angles stay inside the hip's and the ankle's ranges (1 deg; 4 deg: with
        2 deg the ankle sat on its 15 deg stop in late stance and the swing clearance was 1.2 mm,
        with 4 deg 2.9 mm).
    swing_blend_fractions
        The swing's fade-out after toe-off and fade-in before heel strike (fractions of the cycle).
        0.20 out: at toe-off the walking hip is 11.8 deg more flexed than Winter's, and a fade
        over 0.12 asked for 89 rad/s^2 of hip acceleration in swing (Winter's hip 22), whose
        reaction on the shank needed 37 N m RMS of knee torque against 20 on the hanging rig,
        beyond what the muscles give in 11 % of the swing; the valves' lag then made the knee
        oscillate 8 deg either side through the swing (knee 3.85 deg RMS, 6.0 in swing). With
        0.20 and the smooth lift: 1.61 deg (2.06 in swing), hip 0.46 deg (passive, 10 cycles).
    lift_smoothing, bionic_lift_smoothing
        The clearance lift's half-width (fraction of the cycle) as a raised-cosine bump: the hip
        flexion the clearance asks for at each grid step, spread over its neighbours as
        ``max_j dh_j cos^2(pi (i - j) / 2 w)``, so never less than asked. Artificial 0.04: the
        per-step lift (0) was a clip, 3.7 deg of hip within 0.02 of the cycle at 87 %, that the
        Fourier series turned into -50 to -86 rad/s^2 and the PAM knee could not follow. Bionic
        0 (the per-step lift): smoothed by 0.02 or 0.04, the damper's knee landed at 5.2-5.4 deg
        (largest of 4 cycles; 3.9-4.2 with the per-step lift), past the 5 deg a prosthesis
        should land within; the bionic hip's servo follows the clip.
    swing_dorsiflexion_rad, swing_window
        Extra artificial ankle dorsiflexion in swing and its window (start, end, ramp).
    clearance_m, bionic_clearance_m
        Terminal-swing clearance of the artificial and bionic feet (10 mm: heel strike at
        99.0-99.3 % of the cycle). Bionic 20 mm: before the trunk and the load-planned stances it
        moved the bionic heel strike from 45 to 48 % of the cycle and the step-time SI from 13 to
        5 %. With 10 mm the loads are lower (damper, 4 cycles: bionic first peak 1.42 -> 1.21 BW,
        artificial largest stance 1.64 -> 1.45 BW) but the bionic knee lands at 5.5 deg (3.8 with
        20 mm) and echo's peak swing knee falls from 65.5 to 46.5 deg (SI 1.6 -> 36 %).
    clearance_from, clearance_ramp_start
        Where the clearance starts and where it starts ramping to 0 (fractions of each leg's
        cycle).
    landing_speed_m_s
        The heel's downward speed at heel strike: the terminal swing glides to it from the
        clearance (a person's heel lands at 0.05-0.1 m/s vertical; 0.02 and 0.10 changed the
        artificial first peak by < 0.03 BW).
    harmonics, samples
        Fourier smoothing and the grid per cycle.
    output_ankle_margin_rad, output_ankle_clip_width_rad
        The output ankle's smooth saturation inside the ankle's range.
    gait_table_path
        The cycle of the healthy side's hip, knee and ankle the reference is built on: a
        subject's (``brhl run --gait``, written as Winter's table's columns,
        :func:`brhl_ros.gaitfile.cycle.write_cycle_table`); empty, Winter's. The artificial knee
        plays its knee, the construction starts from its hip and ankle, and echo's bionic stance
        knee is its knee half a cycle later; the loads are still planned on Winter's share
        (a gait file's own forces are not used).
    """

    step_length_m: float = DESIGN_STEP_LENGTH_M
    speed_modulation: float = 0.0
    pace: str = "winter"
    toe_off: float = 0.60
    foot_flat: float = 0.21
    heel_rise: float = 0.40
    planned_weight_n: float = field(default_factory=lambda: default_rig_weight_n())
    planned_support_fraction: float = 0.0
    planned_carriage_mass_kg: float = 5.0
    foot: FootCompliance = field(default_factory=rig_foot_compliance)
    contact_tolerance_m: float = 0.0005
    bionic_knee_model: str = "preswing"
    bionic_preswing_window: tuple[float, float] = (0.30, 0.45)
    hip_margin_rad: float = math.radians(1.0)
    ankle_margin_rad: float = math.radians(1.0)
    swing_blend_fractions: tuple[float, float] = (0.20, 0.08)
    lift_smoothing: float = 0.04
    bionic_lift_smoothing: float = 0.0
    swing_dorsiflexion_rad: float = math.radians(10.0)
    swing_window: tuple[float, float, float] = (0.66, 0.96, 0.08)
    clearance_m: float = 0.010
    bionic_clearance_m: float = 0.020
    clearance_from: float = 0.80
    clearance_ramp_start: float = 0.93
    landing_speed_m_s: float = 0.05
    harmonics: int = 20
    samples: int = 600
    output_ankle_margin_rad: float = math.radians(1.0)
    output_ankle_clip_width_rad: float = math.radians(1.0)
    gait_table_path: str = ""

    def __post_init__(self) -> None:
        """Refuse a design that cannot be built (ParameterError quoting the value)."""
        finite = [
            "step_length_m", "speed_modulation", "toe_off", "planned_weight_n",
            "contact_tolerance_m",
            "hip_margin_rad", "ankle_margin_rad", "swing_dorsiflexion_rad", "clearance_m",
            "lift_smoothing", "bionic_lift_smoothing",
            "bionic_clearance_m", "clearance_from", "clearance_ramp_start", "landing_speed_m_s",
            "output_ankle_margin_rad", "output_ankle_clip_width_rad",
        ]
        for name in finite:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
                value
            ):
                raise ParameterError(f"{name} ({value!r}) must be a finite number")
        if not 0.1 <= self.step_length_m <= 1.0:
            raise ParameterError(f"step_length_m ({self.step_length_m}) must be in [0.1, 1.0] m")
        if self.pace not in PACES:
            raise ParameterError(f"pace ({self.pace!r}) must be one of {', '.join(PACES)}")
        if not -0.5 < self.speed_modulation < 0.5:
            raise ParameterError(
                f"speed_modulation ({self.speed_modulation}) must be in (-0.5, 0.5)"
            )
        if not 0.52 <= self.toe_off <= 0.75:
            raise ParameterError(f"toe_off ({self.toe_off}) must be in [0.52, 0.75]")
        if not 0.0 < self.foot_flat <= 0.25:
            raise ParameterError(f"foot_flat ({self.foot_flat}) must be in (0, 0.25]")
        if not self.foot_flat + 0.05 <= self.heel_rise <= 0.47:
            raise ParameterError(
                f"heel_rise ({self.heel_rise}) must be in [foot_flat + 0.05 = "
                f"{self.foot_flat + 0.05:.2f}, 0.47]"
            )
        for name in ("lift_smoothing", "bionic_lift_smoothing"):
            if not 0.0 <= getattr(self, name) <= 0.1:
                raise ParameterError(f"{name} ({getattr(self, name)}) must be in [0, 0.1]")
        if not self.planned_weight_n > 0.0:
            raise ParameterError(f"planned_weight_n ({self.planned_weight_n}) must be > 0 N")
        if not 0.0 <= self.planned_support_fraction <= 0.9:
            raise ParameterError(f"planned_support_fraction ({self.planned_support_fraction}) "
                                 "must be in [0, 0.9]")
        if self.bionic_knee_model not in BIONIC_KNEE_MODELS:
            raise ParameterError(
                f"bionic_knee_model ({self.bionic_knee_model!r}) must be one of "
                f"{', '.join(BIONIC_KNEE_MODELS)}"
            )
        lo, hi = self.bionic_preswing_window
        if not 0.0 <= lo < hi <= self.toe_off:
            raise ParameterError(
                f"bionic_preswing_window ({self.bionic_preswing_window}) must be 0 <= start < "
                f"end <= toe_off ({self.toe_off})"
            )
        if not 0.80 <= self.clearance_from < self.clearance_ramp_start < 1.0:
            raise ParameterError(
                f"clearance_from ({self.clearance_from}) and clearance_ramp_start "
                f"({self.clearance_ramp_start}) must satisfy 0.8 <= from < ramp start < 1"
            )
        out_frac, in_frac = self.swing_blend_fractions
        if not (0.0 < out_frac and 0.0 < in_frac and out_frac + in_frac < 1.0 - self.toe_off):
            raise ParameterError(
                f"swing_blend_fractions ({self.swing_blend_fractions}) must be > 0 and fit in "
                f"the swing ({1.0 - self.toe_off:.2f} of the cycle)"
            )
        for name in ("clearance_m", "bionic_clearance_m", "hip_margin_rad", "ankle_margin_rad"):
            if getattr(self, name) < 0.0:
                raise ParameterError(f"{name} ({getattr(self, name)}) must be >= 0")
        if isinstance(self.harmonics, bool) or not isinstance(self.harmonics, int) or not (
            1 <= self.harmonics <= 60
        ):
            raise ParameterError(f"harmonics ({self.harmonics!r}) must be an integer in [1, 60]")
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or (
            self.samples < 200 or self.samples % 2
        ):
            raise ParameterError(f"samples ({self.samples!r}) must be an even integer >= 200")

    def speed_m_s(self, cadence_steps_per_min: float) -> float:
        """Return the design speed ``v_0 = L f_{step}`` at a cadence (m/s)."""
        return self.step_length_m * cadence_steps_per_min / 60.0


@dataclass
class _Series:
    r"""A periodic Fourier series over the phase: value and its first two time derivatives.

    Evaluated with the angle-addition recursion ``cos((k+1) th)``, ``sin((k+1) th)`` from
    ``cos(k th)``, ``sin(k th)`` (one ``cos`` and one ``sin`` per call). :meth:`fit` weights the
    ``k``-th harmonic of ``N`` by Lanczos' sigma factor

    .. math:: \sigma_k = \operatorname{sinc}\frac{k}{N + 1}
              = \frac{\sin(\pi k / (N + 1))}{\pi k / (N + 1)},

    which damps the Gibbs ringing a truncated series shows next to a kink (the reference's
    stance-to-swing joins): without it the bionic hip's acceleration rang at +-20 rad/s^2 through
    its stance, which the hip servo pressed into the pelvis (C. Lanczos, *Applied Analysis*,
    1956, ch. IV; the overshoot of a step falls from 9 % to about 1 %).
    """

    a0: float
    a: tuple[float, ...]
    b: tuple[float, ...]
    omega: float

    @classmethod
    def fit(
        cls, values: np.ndarray, harmonics: int, cycle_s: float, sigma: bool = True
    ) -> "_Series":
        n = len(values)
        a0, a, b = fit_fourier([i / n for i in range(n)], list(values), harmonics)
        if sigma:
            w = np.sinc(np.arange(1, harmonics + 1) / (harmonics + 1.0))
            a, b = np.asarray(a) * w, np.asarray(b) * w
        return cls(a0, tuple(float(x) for x in a), tuple(float(x) for x in b),
                   2.0 * math.pi / cycle_s)

    def __call__(self, t_s: float) -> tuple[float, float, float]:
        w = self.omega
        th = w * t_s
        c1, s1 = math.cos(th), math.sin(th)
        ck, sk = 1.0, 0.0
        q, dq, ddq = self.a0, 0.0, 0.0
        kk = 0.0
        for ak, bk in zip(self.a, self.b):
            ck, sk = ck * c1 - sk * s1, sk * c1 + ck * s1
            kk += 1.0
            term = ak * ck + bk * sk
            q += term
            dq += kk * (bk * ck - ak * sk)
            ddq -= kk * kk * term
        return q, dq * w, ddq * w * w


class _Construction:
    """The rolling-constraint solve of :class:`WalkingReference` (module docstring), on a grid."""

    def __init__(
        self,
        legs: PlanarLegs,
        gait: GaitReference,
        design: CarriedDesign,
        pace_dv: np.ndarray | None = None,
    ) -> None:
        self.legs, self.d = legs, design
        #: the fixed-point iterations the stance solve took (set by :meth:`stances`' caller)
        self.iterations = 0
        #: the pelvis' speed beside ``v_0`` on the grid (m/s; None: the cosine of the design)
        self.pace_dv = pace_dv
        n = self.n = design.samples
        cycle = gait.cycle_s
        self.cycle_s = cycle
        self.v0 = design.speed_m_s(gait.cadence_steps_per_min)
        hip_r, ankle_r = REFERENCE_LEG.hip_range, REFERENCE_LEG.ankle_range
        self.lo_h = hip_r.min_rad + design.hip_margin_rad
        self.hi_h = hip_r.max_rad - design.hip_margin_rad
        self.lo_a = ankle_r.min_rad + design.ankle_margin_rad
        self.hi_a = ankle_r.max_rad - design.ankle_margin_rad
        ds = 1.0 / n

        def winter(joint: int, shift: float) -> np.ndarray:
            return np.array(
                [gait.joint(joint, ((i * ds + shift) % 1.0) * cycle)[0] for i in range(n)]
            )

        self.knee, self.w_hip, self.w_ankle = winter(1, 0.0), winter(0, 0.0), winter(2, 0.0)
        self.w_bionic_hip = winter(0, 0.5)
        self.bionic_knee = self._bionic_knee_model(winter(1, 0.5))
        table = read_winter_table()
        #: the planned vertical load of each foot on the grid (N): Winter's share of the weight
        self.share = np.array([winter_load_share(i * ds, table) for i in range(n)])
        on_feet_n = design.planned_weight_n * (1.0 - design.planned_support_fraction)
        self.load_a = self.share * on_feet_n
        self.load_b = (1.0 - self.share) * on_feet_n
        self.notes: dict[str, int] = dict.fromkeys(
            ("hip_clipped_artificial", "hip_clipped_bionic", "ankle_clipped", "depth_dropped",
             "heel_rise"), 0
        )

    def contact(self, points: list[tuple[float, float]]) -> str:
        """Return how a stance foot in this pose touches: ``heel``, ``sole`` or ``flat``.

        The rigid sole's vertices (heel first) within ``contact_tolerance_m`` of the lowest touch.
        """
        low = min(p[1] for p in points)
        tol = self.d.contact_tolerance_m
        heel = points[0][1] <= low + tol
        sole = any(p[1] <= low + tol for p in points[1:])
        if heel and sole:
            return "flat"
        return "heel" if heel else "sole"

    def sink_m(self, points: list[tuple[float, float]], force_n: float) -> float:
        """Return the planned depth of a stance foot's rigid sole below the belt under a load."""
        return self.d.foot.sink_m(force_n, self.contact(points))

    def _bionic_knee_model(self, knee_w: np.ndarray) -> np.ndarray:
        d, n = self.d, self.n
        if d.bionic_knee_model == "winter":
            return knee_w
        out = np.zeros(n)
        if d.bionic_knee_model == "preswing":
            lo, hi = d.bionic_preswing_window
            for i in range(n):
                sb = (i / n - 0.5) % 1.0  # the bionic leg's own phase
                if lo < sb <= d.toe_off + 0.02:
                    w = 0.5 - 0.5 * math.cos(math.pi * min(1.0, (sb - lo) / (hi - lo)))
                    out[i] = w * knee_w[i]
        return out

    # ------------------------------------------------------------------ one-step solves
    def travel_m(self, i: int) -> float:
        """Return the hip's travel over the grid step ending at index ``i`` (m)."""
        d, ds, n = self.d, 1.0 / self.n, self.n
        if self.pace_dv is not None:
            dv = self.pace_dv
            v = self.v0 + 0.5 * (dv[(i - 1) % n] + dv[i % n])
        else:
            s = (i - 0.5) * ds
            v = self.v0 * (1.0 + d.speed_modulation * math.cos(4.0 * math.pi * s))
        return v * ds * self.cycle_s

    @staticmethod
    def solve1(
        f: Callable[[float], float], x0: float, target: float, lo: float, hi: float
    ) -> tuple[float, bool]:
        """Return the root of ``f(x) = target`` by Newton (central differences), bounded.

        The second value tells whether the root was clipped to ``[lo, hi]``.
        """
        x = x0
        for _ in range(30):
            r = f(x) - target
            if abs(r) < 1e-10:
                break
            e = 1e-7
            slope = (f(x + e) - f(x - e)) / (2 * e)
            if slope == 0.0:
                break
            x -= r / slope
            x = min(max(x, lo - 0.3), hi + 0.3)
        if x < lo:
            return lo, True
        if x > hi:
            return hi, True
        return x, False

    @staticmethod
    def rolled_m(new: list[tuple[float, float]], old: list[tuple[float, float]]) -> float:
        """Return the hip's travel over the pivot (the new pose's lowest vertex) between poses."""
        j, _ = lowest_point(new)
        return old[j][0] - new[j][0]

    def bionic_stance(self, i: int, hip: float, knee_before: float) -> tuple[float, float]:
        """Return the bionic stance (hip, knee) at grid ``i`` carrying the pelvis ``travel_m(i)``.

        The knee as modelled (straight for a stance-locked knee) while the hip can carry the
        pelvis; once the hip reaches its extension margin the hip stays there and the knee gives
        (flexes) just enough to carry it on (a passive knee breaks in terminal stance when the hip
        can extend no more), never extending again.
        """
        legs = self.legs
        knee = max(self.bionic_knee[i % self.n], knee_before if hip <= self.lo_h else 0.0)
        old = legs.bionic(hip, knee_before)
        h, clipped = self.solve1(
            lambda x: self.rolled_m(legs.bionic(x, knee), old), hip, self.travel_m(i),
            self.lo_h, self.hi_h,
        )
        if not clipped or h > self.lo_h:
            return h, knee
        self.notes["hip_clipped_bionic"] += 1
        k, _ = self.solve1(
            lambda x: self.rolled_m(legs.bionic(self.lo_h, x), old), knee, self.travel_m(i),
            knee, math.radians(70.0),
        )
        return self.lo_h, k

    def bionic_trailing(
        self, i: int, hip: float, knee: float, height_m: float
    ) -> tuple[float, float]:
        """Return the trailing bionic (hip, knee) of the first double support at grid ``i``.

        The hip and knee keep the toe where it is, at its planned depth below a pelvis at
        ``height_m`` (its load leaving it); the knee may extend to keep the toe down (a passive
        knee extends under a forefoot load) but not past straight. Solved by Newton from the
        previous pose, a step of at most 2 deg per joint; where no such pose exists (a foot
        without an ankle cannot push the pelvis forward any longer) the toe leaves the belt
        early: the leg holds its pose until its swing starts.
        """
        legs, load = self.legs, self.load_b[i % self.n]
        old = legs.bionic(hip, knee)
        x = np.array([hip, knee])
        limit = math.radians(2.0)

        def residual(y: np.ndarray) -> np.ndarray:
            pts = legs.bionic(float(y[0]), float(y[1]))
            depth = lowest_point(pts)[1] - self.sink_m(pts, load)
            return np.array([self.rolled_m(pts, old) - self.travel_m(i), depth - height_m])

        x = _newton2(residual, x, 0.02)
        h, k = float(x[0]), float(x[1])
        solved = (
            bool(np.all(np.isfinite(x))) and float(np.max(np.abs(residual(x)))) < 1e-6
            and abs(h - hip) <= limit and abs(k - knee) <= limit
            and self.lo_h <= h <= self.hi_h and k >= 0.0
        )
        if solved:
            return h, k
        self.notes["depth_dropped"] += 1
        return hip, knee

    def artificial_single(self, i: int, hip: float, ankle: float) -> tuple[float, float]:
        """Return the artificial (hip, ankle) of single support at grid ``i``.

        The foot flat, or the heel rising once the flat foot's ankle would leave its design range.
        """
        legs, n = self.legs, self.n
        lo_a, hi_a = self.lo_a, self.hi_a
        k, k0 = self.knee[i % n], self.knee[(i - 1) % n]
        old = legs.artificial(hip, k0, ankle)
        step = self.travel_m(i)

        def flat(x: float) -> float:
            return self.rolled_m(legs.artificial(x, k, min(max(k - x, lo_a), hi_a)), old)

        h, clipped = self.solve1(flat, hip, step, self.lo_h, self.hi_h)
        a = k - h
        if clipped or a > hi_a or a < lo_a:
            if a > hi_a or a < lo_a:
                self.notes["heel_rise"] += 1
            else:
                self.notes["hip_clipped_artificial"] += 1
            a, c2 = self.solve1(
                lambda x: self.rolled_m(legs.artificial(h, k, x), old),
                min(max(a, lo_a), hi_a), step, lo_a, hi_a,
            )
            self.notes["ankle_clipped"] += c2
        return h, a

    def artificial_rolling(
        self, i: int, hip: float, ankle: float, sole_rad: float
    ) -> tuple[float, float]:
        """Return the artificial (hip, ankle) at grid ``i`` with the sole at ``sole_rad``.

        The hip from the x rate over the pivot, the ankle ``k - h + sole_rad`` (the sole's angle,
        + toe up, prescribed: the heel rocker lowering the foot to flat).
        """
        legs, n = self.legs, self.n
        lo_a, hi_a = self.lo_a, self.hi_a
        k, k0 = self.knee[i % n], self.knee[(i - 1) % n]
        old = legs.artificial(hip, k0, ankle)

        def rolled(x: float) -> float:
            a = min(max(k - x + sole_rad, lo_a), hi_a)
            return self.rolled_m(legs.artificial(x, k, a), old)

        h, clipped = self.solve1(rolled, hip, self.travel_m(i), self.lo_h, self.hi_h)
        self.notes["hip_clipped_artificial"] += clipped
        return h, min(max(k - h + sole_rad, lo_a), hi_a)

    def artificial_double(
        self, i: int, hip: float, ankle: float, depth_m: float
    ) -> tuple[float, float]:
        """Return the artificial (hip, ankle) of double support at grid ``i``.

        The x rate and the foot's lowest point at ``depth_m`` below the hip (Newton in two
        unknowns); where that has no solution inside the ranges the depth constraint is dropped.
        """
        legs, n = self.legs, self.n
        k, k0 = self.knee[i % n], self.knee[(i - 1) % n]
        old = legs.artificial(hip, k0, ankle)
        target = np.array([self.travel_m(i), depth_m])

        def residual(x: np.ndarray) -> np.ndarray:
            pts = legs.artificial(float(x[0]), k, float(x[1]))
            return np.array([self.rolled_m(pts, old), lowest_point(pts)[1]]) - target

        x = np.array([hip, ankle])
        x = _newton2(residual, x, 0.05)  # damped: at most 0.05 rad per iteration
        h, a = float(x[0]), float(x[1])
        inside = self.lo_h <= h <= self.hi_h and self.lo_a <= a <= self.hi_a
        if inside and np.max(np.abs(residual(x))) < 1e-6:
            return h, a
        self.notes["depth_dropped"] += 1
        h, a = min(max(h, self.lo_h), self.hi_h), min(max(a, self.lo_a), self.hi_a)
        step = self.travel_m(i)
        if h in (self.lo_h, self.hi_h):
            a, _ = self.solve1(
                lambda y: self.rolled_m(legs.artificial(h, k, y), old), a, step,
                self.lo_a, self.hi_a,
            )
        else:
            h, _ = self.solve1(
                lambda y: self.rolled_m(legs.artificial(y, k, a), old), h, step,
                self.lo_h, self.hi_h,
            )
        return h, a

    # ------------------------------------------------------------------ the cycle
    def stances(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
        """Return the stance solution and the fixed-point iterations it took.

        Artificial hip, ankle, bionic hip, pelvis height on the grid; NaN in the swings. Every
        depth is the rigid sole's planned sink under the foot's planned load (:meth:`sink_m`).
        The pelvis height is set, in turn, by the bionic leg (straight in stance: one degree of
        freedom, which the x rate takes) from its heel strike at 0.5 to the artificial heel
        strike at 1; by the artificial leg's flat foot from ``foot_flat`` to ``heel_rise``; and
        in between, on the artificial heel rocker (0 .. ``foot_flat``) and its heel rise
        (``heel_rise`` .. 0.5), by design: a cubic Hermite joining the heights and slopes at
        both ends, which the artificial hip and ankle follow (the x rate and the depth). In the
        first double support the trailing bionic knee gives as its load leaves it; in the
        second the artificial leg follows the bionic one. The heights at 0.5 and at
        ``foot_flat`` are fixed points of the loop.
        """
        d, n, legs = self.d, self.n, self.legs
        i_tob = int(round((d.toe_off - 0.5) * n))
        i_half, i_to = n // 2, int(round(d.toe_off * n))
        i_ff, i_hr = int(round(d.foot_flat * n)), int(round(d.heel_rise * n))
        ha, aa, hb, zp = (np.full(n, np.nan) for _ in range(4))
        knee, kb = self.knee, self.bionic_knee
        load_a, load_b = self.load_a, self.load_b
        pose = legs.artificial(self.w_hip[i_half], knee[i_half], knee[i_half] - self.w_hip[i_half])
        z05 = lowest_point(pose)[1] - self.sink_m(pose, load_a[i_half])
        flat_end: tuple[float, float, float] | None = None  # the flat foot's start at foot_flat
        iterations = 0
        h = a = 0.0
        for iterations in range(1, 41):
            for key in self.notes:
                self.notes[key] = 0
            # the bionic heel strike at 0.5: its hip for the unloaded heel pad at the belt

            def bionic_height(x: float) -> float:
                pts = legs.bionic(x, kb[i_half])
                return lowest_point(pts)[1] - self.sink_m(pts, load_b[i_half])

            hb05, _ = self.solve1(bionic_height, self.w_bionic_hip[i_half], z05, 0.0, self.hi_h)
            hb[i_half], zp[i_half] = hb05, z05
            h = hb05
            for i in range(i_half + 1, n + 1):
                h, kb[i % n] = self.bionic_stance(i, h, kb[(i - 1) % n])
                hb[i % n] = h
                pts = legs.bionic(h, kb[i % n])
                zp[i % n] = lowest_point(pts)[1] - self.sink_m(pts, load_b[i % n])
            # the artificial heel strike at 0: Winter's ankle, the hip for heel contact
            a = min(max(self.w_ankle[0], self.lo_a), self.hi_a)

            def artificial_depth(x: float) -> float:
                pts = legs.artificial(x, knee[0], a)
                return lowest_point(pts)[1] - self.sink_m(pts, load_a[0])

            h, _ = self.solve1(artificial_depth, self.w_hip[0], zp[0], 0.0, self.hi_h)
            ha[0], aa[0] = h, a
            # the heel rocker: the designed height (the first pass lowers the sole to flat)
            phi0 = h - knee[0] + a  # the sole's angle at heel strike (+ toe up)
            hbi = hb[0]
            rocker = None
            if flat_end is not None:
                rocker = _quintic(_ends(zp, 0, -1), flat_end, i_ff)
            for i in range(1, i_ff + 1):
                if rocker is None:
                    w = 1.0 - _smoothstep(i / i_ff)
                    h, a = self.artificial_rolling(i, h, a, phi0 * w)
                    pts = legs.artificial(h, knee[i], a)
                    zp[i] = lowest_point(pts)[1] - self.sink_m(pts, load_a[i])
                else:
                    prev = legs.artificial(h, knee[i - 1], a)
                    zp[i] = rocker[i]
                    h, a = self.artificial_double(i, h, a, zp[i] + self.sink_m(prev, load_a[i]))
                ha[i], aa[i] = h, a
                if i <= i_tob:
                    hbi, kb[i] = self.bionic_trailing(i, hbi, kb[i - 1], zp[i])
                    hb[i] = hbi
            # the flat foot carries the pelvis (the heel rising early if the ankle runs out)
            for i in range(i_ff + 1, i_hr + 1):
                h, a = self.artificial_single(i, h, a)
                ha[i], aa[i] = h, a
                pts = legs.artificial(h, knee[i], a)
                zp[i] = lowest_point(pts)[1] - self.sink_m(pts, load_a[i])
                if i <= i_tob:
                    hbi, kb[i] = self.bionic_trailing(i, hbi, kb[i - 1], zp[i])
                    hb[i] = hbi
            z1, d1, c1 = _ends(zp, i_ff + 1, +1)  # one step back, to foot_flat itself
            new_flat_end = (z1 - d1 + 0.5 * c1, d1 - c1, c1)
            # the heel rise: the designed height down to the bionic heel strike's
            bionic_start = _ends(zp, i_half, +1)
            rise = _quintic(_ends(zp, i_hr, -1), (z05, *bionic_start[1:]), i_half - i_hr)
            for i in range(i_hr + 1, i_half + 1):
                prev = legs.artificial(h, knee[i - 1], a)
                zp[i] = rise[i - i_hr]
                h, a = self.artificial_double(i, h, a, zp[i] + self.sink_m(prev, load_a[i]))
                ha[i], aa[i] = h, a
            pts = legs.artificial(h, knee[i_half], a)
            z_new = float(lowest_point(pts)[1] - self.sink_m(pts, load_a[i_half]))
            moved = abs(z_new - z05)
            if flat_end is not None:
                moved = max(moved, abs(new_flat_end[0] - flat_end[0]))
            flat_end = new_flat_end
            if moved < 1e-7 and rocker is not None:
                break
            z05 = 0.5 * (z05 + z_new)
        for i in range(i_half + 1, i_to + 1):
            prev = legs.artificial(h, knee[i - 1], a)
            h, a = self.artificial_double(i, h, a, zp[i] + self.sink_m(prev, load_a[i]))
            ha[i], aa[i] = h, a
        return ha, aa, hb, zp, iterations

    def swings(self, ha: np.ndarray, aa: np.ndarray, hb: np.ndarray, zp: np.ndarray) -> None:
        """Fill the swings in place: blends, swing dorsiflexion, terminal-swing clearance."""
        d, n, legs = self.d, self.n, self.legs
        i_tob = int(round((d.toe_off - 0.5) * n))
        i_half, i_to = n // 2, int(round(d.toe_off * n))
        base_ankle = self.w_ankle.copy()
        if d.swing_dorsiflexion_rad:
            for i in range(n):
                base_ankle[i] += d.swing_dorsiflexion_rad * flat_window(i / n, *d.swing_window)[0]
        out_frac, in_frac = d.swing_blend_fractions
        self._blend_late(ha, self.w_hip, i_to, n, out_frac, in_frac)
        self._blend_late(aa, base_ankle, i_to, n, out_frac, in_frac)
        self._blend_hermite(hb, self.w_bionic_hip, i_tob, i_half)
        knee = self.knee

        def artificial_low(i: int, hip: float) -> float:
            return zp[i % n] + legs.lowest_m(legs.artificial(hip, knee[i % n], aa[i % n]))

        def bionic_low(i: int, hip: float) -> float:
            return zp[i % n] + legs.lowest_m(legs.bionic(hip, 0.0))

        i_glide = int(round(d.clearance_ramp_start * n))
        self.notes["clearance_lifted"] = self._lift(
            ha, artificial_low, d.clearance_m, int(round(d.clearance_from * n)), i_glide, n,
            d.lift_smoothing,
        )
        self.notes["bionic_clearance_lifted"] = self._lift(
            hb, bionic_low, d.bionic_clearance_m, int(round((d.clearance_from - 0.5) * n)),
            i_glide - i_half, i_half, d.bionic_lift_smoothing,
        )
        self._glide(ha, artificial_low, i_glide, n)
        self._glide(hb, bionic_low, i_glide - i_half, i_half)
        swing = range(i_to + int(0.05 * (n - i_to)), n - int(0.05 * (n - i_to)))
        self.design_clearance_min_m = min(artificial_low(i, ha[i % n]) for i in swing)

    def _lift(
        self,
        hips: np.ndarray,
        low: Callable[[int, float], float],
        clearance_m: float,
        i_from: int,
        i_ramp: int,
        i_strike: int,
        smoothing: float = 0.0,
    ) -> int:
        """Flex the hip where the foot would pass closer than ``c(s)`` above the ground.

        Each grid step's lift ``dh_i`` (the flexion that puts the foot at the clearance) is spread
        as a raised-cosine bump of half-width ``w`` = ``smoothing`` of the cycle,
        ``max_j dh_j cos^2(pi (i - j) / 2 w)``: never less than asked, and smooth
        (:class:`CarriedDesign`'s ``lift_smoothing``); 0, the lift of each step alone.
        """
        lifted = 0
        if clearance_m <= 0.0:
            return lifted
        n = len(hips)
        before = hips.copy()
        for i in range(i_from, i_ramp + 1):
            c = clearance_m
            if low(i, hips[i]) < c:
                hips[i], _ = self.solve1(lambda x: low(i, x), hips[i], c, hips[i], self.hi_h)
                lifted += 1
        w = int(round(smoothing * n))
        if w < 1 or not lifted:
            return lifted
        dh = np.zeros(n)
        for i in range(i_from, i_ramp + 1):
            dh[i % n] = hips[i % n] - before[i % n]
        out = dh.copy()
        for j in range(i_from, i_ramp + 1):
            if dh[j % n] <= 0.0:
                continue
            for i in range(j - w + 1, j + w):
                k = math.cos(0.5 * math.pi * (i - j) / w) ** 2
                out[i % n] = max(out[i % n], dh[j % n] * k)
        for i in range(i_from - w, i_ramp + w):
            hips[i % n] = before[i % n] + out[i % n]
        return lifted

    def _glide(
        self, hips: np.ndarray, low: Callable[[int, float], float], i_from: int, i_strike: int
    ) -> None:
        """Bring the swing foot down to the belt along a cubic Hermite of its height.

        From its height and descent rate at ``i_from`` to the belt at the heel strike
        ``i_strike``, touching down at ``landing_speed_m_s``; the hip (flexing or extending,
        inside its range) puts the foot's lowest point on it.
        """
        d, n = self.d, self.n
        dt = self.cycle_s / n
        c0 = low(i_from, hips[i_from % n])
        rate0 = c0 - low(i_from - 1, hips[(i_from - 1) % n])
        path = _hermite(c0, rate0, 0.0, -d.landing_speed_m_s * dt, i_strike - i_from)
        for i in range(i_from + 1, i_strike):
            hips[i % n], _ = self.solve1(
                lambda x: low(i, x), hips[i % n], float(path[i - i_from]), self.lo_h, self.hi_h
            )

    def _blend_late(
        self, arr: np.ndarray, base: np.ndarray, i0: int, i1: int, out_frac: float,
        in_frac: float,
    ) -> None:
        """Blend a swing: fade the stance ends' differences from ``base`` out and in.

        The stance-end difference from ``base`` fades out over ``out_frac`` of the cycle, the next
        stance's start difference fades in over the last ``in_frac`` (smoothstep each); ``base``
        (Winter's) is kept between.
        """
        n = self.n
        d0, d1 = arr[i0 % n] - base[i0 % n], arr[i1 % n] - base[i1 % n]
        n_out, n_in = max(1, int(round(out_frac * n))), max(1, int(round(in_frac * n)))
        for i in range(i0 + 1, i1):
            u1 = min(1.0, (i - i0) / n_out)
            u2 = max(0.0, 1.0 - (i1 - i) / n_in)
            b1, b2 = 3 * u1 * u1 - 2 * u1**3, 3 * u2 * u2 - 2 * u2**3
            arr[i % n] = base[i % n] + d0 * (1.0 - b1) + d1 * b2

    def _blend_hermite(self, arr: np.ndarray, base: np.ndarray, i0: int, i1: int) -> None:
        """Blend a swing: a cubic Hermite of the difference from ``base``.

        The difference is carried from the stance end's value and slope to the next stance
        start's (slopes one-sided over two grid steps).
        """
        n, m = self.n, i1 - i0
        d0, d1 = arr[i0 % n] - base[i0 % n], arr[i1 % n] - base[i1 % n]
        m0 = ((arr[i0 % n] - arr[(i0 - 2) % n]) - (base[i0 % n] - base[(i0 - 2) % n])) * m / 2.0
        m1 = ((arr[(i1 + 2) % n] - arr[i1 % n]) - (base[(i1 + 2) % n] - base[i1 % n])) * m / 2.0
        for i in range(i0 + 1, i1):
            u = (i - i0) / m
            u2, u3 = u * u, u * u * u
            arr[i % n] = base[i % n] + (
                (2 * u3 - 3 * u2 + 1) * d0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * d1
                + (u3 - u2) * m1
            )


class WalkingReference:
    """The rig's joint references over time: the carried reference (module docstring).

    Parameters
    ----------
    legs
        The rig's planar kinematics.
    cadence_steps_per_min
        Cadence (one gait cycle = two steps).
    design
        The construction's parameters.
    start_phase
        The gait phase at the rig's t = 0.

    Attributes
    ----------
    design_speed_m_s
        ``v_0``: the speed the stance feet carry the pelvis at (m/s), the default belt speed.
    report
        The construction's counts (grid steps where a hip reached its margin, depth constraints
        dropped, heel-rise steps, clearance lifts), the fixed-point iterations, the designed swing
        clearance and the angle ranges.
    raw
        The grid solution before smoothing (rad, m).
    """

    def __init__(
        self,
        legs: PlanarLegs,
        cadence_steps_per_min: float = 105.0,
        design: CarriedDesign | None = None,
        start_phase: float = START_PHASE,
    ) -> None:
        self.design = d = CarriedDesign() if design is None else design
        table = None
        if d.gait_table_path:
            from ..tables import load_winter_table

            table = load_winter_table(d.gait_table_path)
        self.gait = GaitReference(cadence_steps_per_min, table=table)
        self.cycle_s = cycle = self.gait.cycle_s
        self.start_phase = start_phase
        self._offset_s = start_phase * cycle
        self.legs = legs
        grid = [i * cycle / d.samples for i in range(d.samples)]
        self._pace_dv: np.ndarray | None = None
        if d.pace == "winter":  # the pace of Winter's fore-aft forces
            self._pace_dv = self._winter_pace(grid)
        c = self._build(_Construction(legs, self.gait, d, self._pace_dv))
        iterations = c.iterations
        names = ("artificial_hip", "artificial_ankle", "bionic_hip", "height")
        ha, aa, hb, zp = (self.raw[k] for k in names)
        self._plan_loads(c, grid)

        def smoothing_deg(series: _Series, values: np.ndarray) -> float:
            err = [series(t)[0] - v for t, v in zip(grid, values)]
            return math.degrees(float(np.sqrt(np.mean(np.square(err)))))

        self.report = {
            "iterations": iterations,
            **c.notes,
            "design_clearance_min_m": float(c.design_clearance_min_m),
            "artificial_hip_range_rad": (float(np.min(ha)), float(np.max(ha))),
            "artificial_ankle_range_rad": (float(np.min(aa)), float(np.max(aa))),
            "bionic_hip_range_rad": (float(np.min(hb)), float(np.max(hb))),
            "height_range_m": (float(np.min(zp)), float(np.max(zp))),
            "smoothing_rms_deg": (
                smoothing_deg(self._hip, ha), smoothing_deg(self._ankle, aa),
                smoothing_deg(self._bionic_hip, hb),
            ),
        }

    def _build(self, c: "_Construction") -> "_Construction":
        """Solve the construction, keep its grid solution and fit the series; return it."""
        d, cycle = self.design, self.cycle_s
        self.design_speed_m_s = c.v0
        ha, aa, hb, zp, c.iterations = c.stances()
        c.swings(ha, aa, hb, zp)
        self.raw = {
            "artificial_hip": ha, "artificial_ankle": aa, "bionic_hip": hb, "height": zp,
            "artificial_knee": c.knee, "bionic_knee_model": c.bionic_knee,
        }
        self._hip = _Series.fit(ha, d.harmonics, cycle)
        self._ankle = _Series.fit(aa, d.harmonics, cycle)
        self._bionic_hip = _Series.fit(hb, d.harmonics, cycle)
        self._height = _Series.fit(zp, d.harmonics, cycle)
        return c

    def _legs_com(self, c: "_Construction", grid: list[float]) -> tuple[np.ndarray, ...]:
        """Return both legs' mass-weighted centre of mass beside the hips on the grid (m).

        ``(x, z)`` already divided by the fore-aft and the vertical moving mass, and the masses
        ``(M_x, M_z)``: the rig's centre of mass is the pelvis plus these (:meth:`_plan_loads`).
        """
        from ..models import feedforward as ff_model

        d, g0 = self.design, G0_M_S2
        geometry = self.legs.geometry
        ft = REFERENCE_LEG.foot
        art = ff_model.chain_from_leg()
        bio = ff_model.prosthesis_chain(
            art[0], REFERENCE_LEG.shank.length_m, geometry.bionic_shank_mass_kg,
            geometry.bionic_shank_com_from_knee_m, geometry.bionic_foot_mass_kg, ft.length_m,
            0.5 * ft.length_m - ft.ankle_from_heel_m + geometry.bionic_alignment_m,
            geometry.bionic_sole_height_m,
        )
        mz = d.planned_weight_n / g0
        mx = mz + d.planned_carriage_mass_kg
        n = len(grid)
        xs, zs = np.zeros(n), np.zeros(n)
        for k, t in enumerate(grid):
            hip, knee, ankle = self._hip(t)[0], self.gait.joint(1, t)[0], self._ankle(t)[0]
            bknee = c.bionic_knee[k]
            if d.toe_off - 0.5 < k / n < 0.5:  # the bionic swing
                bknee = self.gait.joint(1, t + 0.5 * self.cycle_s)[0]
            ax_, az_, ma = ff_model.chain_com_m((hip, knee, ankle), art)
            bx_, bz_, mb = ff_model.chain_com_m((self._bionic_hip(t)[0], bknee, 0.0), bio)
            xs[k] = (ma * ax_ + mb * bx_) / mx
            zs[k] = (ma * az_ + mb * bz_) / mz
        return xs, zs, np.array([mx, mz])

    def _winter_pace(self, grid: list[float]) -> np.ndarray:
        r"""Return the pelvis' speed beside ``v_0`` that gives Winter's fore-aft forces (m/s).

        The pelvis accelerates as Winter's two feet's fore-aft forces per kilogram ask of a
        person's centre of mass (``a(s) = F_x(s) + F_x(s + 1/2)``, N/kg, its cycle mean removed:
        the rig walks at a steady speed); its speed is the periodic integral (zero mean), taken on
        the Fourier harmonics of the grid. The legs' own motion is left to the plan
        (:meth:`_plan_loads`): their mass share is a person's (30 % of the rig, 32 % of a person,
        :mod:`~brhl_ros.sim.biped_geometry`), and the pelvis' speed corrected for it (the swing
        leg moves 2-3 m/s past the hip) swings by +-0.25 m/s, which the straight bionic stance
        cannot carry within its hip's range.
        """
        n = len(grid)
        table = read_winter_table()
        pct = np.asarray(table.numbers("pct"), float) / 100.0
        fx = np.asarray(table.numbers("hGRF_N_per_kg"), float)
        keep = pct < 1.0
        s = np.arange(n) / n
        a = np.interp(s, pct[keep], fx[keep], period=1.0)
        a = a + np.interp((s + 0.5) % 1.0, pct[keep], fx[keep], period=1.0)
        w = 2.0 * math.pi * np.fft.rfftfreq(n, d=self.cycle_s / n)
        spectrum = np.fft.rfft(a - a.mean())
        dv = np.zeros_like(spectrum)
        dv[1:] = spectrum[1:] / (1j * w[1:])
        harmonics = self.design.harmonics
        dv[harmonics + 1:] = 0.0
        return np.fft.irfft(dv, n)

    def _plan_loads(self, c: "_Construction", grid: list[float]) -> None:
        r"""Plan the feet's ground forces from the whole rig's centre of mass (Newton).

        .. math:: F_x = M_x \ddot x_c, \qquad F_z = M_z (g + \ddot z_c) - f W

        with ``x_c``, ``z_c`` the centre of mass of the pelvis (its designed travel and height,
        :meth:`pace_profile`, :meth:`height_profile`) and both legs (their reference angles; the
        bionic knee as modelled in stance, Winter's half a cycle later in swing), ``M_z`` the
        planned weight's mass and ``M_x`` that plus the fore-aft carriage (it moves with the
        pelvis), both smoothed like the angles (``harmonics``) and differentiated analytically;
        ``f W`` the slider's constant body-weight support
        (:attr:`CarriedDesign.planned_support_fraction` of the planned weight); each foot takes
        Winter's share of both components (:func:`winter_load_share`).
        """
        d = self.design
        legs_x, legs_z, (mx, mz) = self._legs_com(c, grid)
        pace = self.pace_profile()
        xs = np.array([pace(t - self._offset_s)[0] for t in grid]) + legs_x
        zs = np.array([self._height(t)[0] for t in grid]) + legs_z
        self._com_x = _Series.fit(xs, d.harmonics, self.cycle_s)
        self._com_z = _Series.fit(zs, d.harmonics, self.cycle_s)
        self._masses = (float(mx), float(mz))
        self._support_n = d.planned_support_fraction * d.planned_weight_n
        phases = np.linspace(0.0, 1.0, 501)
        table = read_winter_table()
        self._share = (phases, np.array([winter_load_share(p, table) for p in phases]))

    def planned_foot_forces(
        self, t_s: float
    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """Return each foot's planned ground force at ``t_s``: ((Fx, Fz) artificial, bionic) (N).

        :meth:`_plan_loads`: the force Newton asks of the designed motion, shared as in Winter's
        gait.
        """
        t = t_s + self._offset_s
        mx, mz = self._masses
        fx = mx * self._com_x(t)[2]
        fz = mz * (G0_M_S2 + self._com_z(t)[2]) - self._support_n
        w = float(np.interp(self.phase(t_s), *self._share))
        return (w * fx, w * fz), ((1.0 - w) * fx, (1.0 - w) * fz)

    def phase(self, t_s: float) -> float:
        """Return the gait phase in [0, 1) at the rig's time ``t_s``."""
        return ((t_s + self._offset_s) / self.cycle_s) % 1.0

    def artificial(self, t_s: float):
        """Return ((hip, knee, ankle), their rates, their accelerations) at ``t_s`` (rad, s)."""
        t = t_s + self._offset_s
        h = self._hip(t)
        k = self.gait.joint(1, t)
        a = self._ankle(t)
        r = REFERENCE_LEG.ankle_range
        m = self.design.output_ankle_margin_rad
        width = self.design.output_ankle_clip_width_rad
        a0, slope = soft_clip(a[0], r.min_rad + m, r.max_rad - m, width)
        return (h[0], k[0], a0), (h[1], k[1], a[1] * slope), (h[2], k[2], a[2] * slope)

    def bionic_hip(self, t_s: float) -> tuple[float, float, float]:
        """Return the bionic hip's (angle, rate, acceleration) at ``t_s``."""
        return self._bionic_hip(t_s + self._offset_s)

    def bionic_knee(self, t_s: float) -> tuple[float, float, float]:
        """Return Winter's knee half a cycle later (a knee echoing the artificial one)."""
        return self.gait.joint(1, t_s + self._offset_s + 0.5 * self.cycle_s)

    def sample(self, t_s: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Return the /gait/reference sample at ``t_s``.

        Positions and rates of (artificial hip, knee, ankle, bionic hip).
        """
        (h, k, a), (hd, kd, ad), _ = self.artificial(t_s)
        bh, bhd, _ = self.bionic_hip(t_s)
        return (h, k, a, bh), (hd, kd, ad, bhd)

    def pace_profile(self) -> Callable[[float], tuple[float, float]]:
        r"""Return the pelvis' designed travel beside a steady one: ``t_s -> (dx m, dv m/s)``.

        With ``v(s) = v_0 (1 + m \cos 4 \pi s)`` the pelvis is ``dx = v_0 T m \sin(4 \pi s) /
        (4 \pi)`` ahead of a point moving at ``v_0``, at ``dv = v_0 m \cos 4 \pi s`` (both 0 for
        ``m`` = 0).
        """
        v0, m, cycle = self.design_speed_m_s, self.design.speed_modulation, self.cycle_s
        if self._pace_dv is not None:
            n = len(self._pace_dv)
            w = 2.0 * math.pi * np.fft.rfftfreq(n, d=cycle / n)
            spec = np.fft.rfft(self._pace_dv)
            spec[0] = 0.0
            spec[1:] /= 1j * w[1:]
            dx = np.fft.irfft(spec, n)
            phases = np.arange(n + 1) / n
            dx_table = np.append(dx, dx[0])
            dv_table = np.append(self._pace_dv, self._pace_dv[0])

            def table(t_s: float) -> tuple[float, float]:
                s = self.phase(t_s)
                return (float(np.interp(s, phases, dx_table)),
                        float(np.interp(s, phases, dv_table)))

            return table
        amp = v0 * cycle * m / (4.0 * math.pi)

        def pace(t_s: float) -> tuple[float, float]:
            a = 4.0 * math.pi * self.phase(t_s)
            return amp * math.sin(a), v0 * m * math.cos(a)

        return pace

    def height_profile(
        self, lift_m: float = 0.0, samples: int = HEIGHT_TABLE_SAMPLES
    ) -> Callable[[float], tuple[float, float]]:
        """Return the construction's pelvis height ``lift_m`` higher: ``t_s -> (z m, dz/dt m/s)``.

        The height at which the stance foot's rigid sole (heel pad flush) touches the ground. The
        vertical guidance evaluates it at every physics step, so the Fourier series is tabulated
        (``samples`` per cycle) and interpolated linearly: at the default 2000 samples the error
        is below ``z'' (T/2000)^2 / 8 < 1e-6`` m (a guidance force below 3 mN).
        """
        series, offset, cycle = self._height, self._offset_s, self.cycle_s
        zs, dzs = [], []
        for k in range(samples + 1):
            z, dz, _ = series(k * cycle / samples)
            zs.append(z + lift_m)
            dzs.append(dz)
        scale = samples / cycle

        def height(t_s: float) -> tuple[float, float]:
            x = ((t_s + offset) % cycle) * scale
            i = int(x)
            if i >= samples:
                i = samples - 1
            f = x - i
            return zs[i] + f * (zs[i + 1] - zs[i]), dzs[i] + f * (dzs[i + 1] - dzs[i])

        return height


def default_rig_weight_n() -> float:
    """Return the default walking rig's weight on its feet (N): its URDF's slider mass x 9.81.

    The mass of every link the vertical slider carries in ``urdf/brhl_biped.urdf``
    (:func:`~brhl_ros.sim.biped_geometry.slider_mass_kg`), 75.0014 kg: the weight
    :func:`brhl_ros.params.plant.reference_plan` gives the default rig, rounded as it rounds.
    """
    global _DEFAULT_WEIGHT_N
    if _DEFAULT_WEIGHT_N is None:
        from ..resources import share_file
        from .biped_geometry import slider_mass_kg

        _DEFAULT_WEIGHT_N = round(slider_mass_kg(share_file("urdf", "brhl_biped.urdf")) * G0_M_S2,
                                  6)
    return _DEFAULT_WEIGHT_N


_DEFAULT_WEIGHT_N: float | None = None


def design_for(values) -> CarriedDesign:
    """Return the design of a node's ``bionic_knee_model`` and ``plan.*`` parameters.

    ``plan.weight_n`` is the rig's weight (:attr:`CarriedDesign.planned_weight_n`),
    ``plan.bws_fraction`` the share the body-weight support takes off the feet,
    ``plan.heel_stiffness_n_m`` and ``plan.sole_stiffness_n_m`` the feet's compliance the sinks
    are planned for (:attr:`CarriedDesign.foot`); absent or 0, the default rig's
    (:func:`default_rig_weight_n`, no support, :func:`rig_foot_compliance`); ``gait_table_path``
    the healthy side's cycle (empty: Winter's); everything else the default design's.
    """
    def given(key: str) -> float | None:
        v = float(values.get(key, 0.0) or 0.0)
        return v if v > 0.0 else None

    foot = rig_foot_compliance()
    heel, sole = given("plan.heel_stiffness_n_m"), given("plan.sole_stiffness_n_m")
    foot = replace(
        foot,
        heel_stiffness_n_m=foot.heel_stiffness_n_m if heel is None else heel,
        sphere_stiffness_n_m=foot.sphere_stiffness_n_m if sole is None else sole,
    )
    return CarriedDesign(
        bionic_knee_model=str(values.get("bionic_knee_model", "preswing")),
        planned_weight_n=given("plan.weight_n") or default_rig_weight_n(),
        planned_support_fraction=given("plan.bws_fraction") or 0.0,
        foot=foot,
        gait_table_path=str(values.get("gait_table_path", "") or ""),
    )


#: References built in this process, by rig (URDF file and its contents' stamp, geometry),
#: cadence, start phase and design: a trial of ``brhl tune`` or a test builds each only once.
_BUILT: dict[tuple, WalkingReference] = {}
#: How many references :data:`_BUILT` keeps (the oldest goes first).
_BUILT_MAX = 8


def walking_reference(
    sim, cadence: float, start_phase: float = START_PHASE, design: CarriedDesign | None = None
) -> WalkingReference:
    """Return the rig's reference at a cadence, built on the rig ``sim``'s kinematics.

    The same rig, cadence and design give the same reference in every process (the plant's, the
    gait reference node's). A reference is read only, so one already built in this process for
    the same URDF (path, size and modification time), geometry, cadence, start phase and design
    is returned again rather than rebuilt (a few seconds each), and one built on this machine
    from the same files, values and code is read from disk
    (:mod:`brhl_ros.sim.reference_cache`).
    """
    from . import reference_cache

    design = CarriedDesign() if design is None else design
    key = None
    path = getattr(sim, "urdf_path", None)
    if path is not None:
        st = path.stat()
        key = (str(path.resolve()), st.st_size, st.st_mtime_ns, sim.geometry, float(cadence),
               float(start_phase), design)
        if key in _BUILT:
            return _BUILT[key]
        files = [path] + ([Path(design.gait_table_path)] if design.gait_table_path else [])
        disk_key = reference_cache.reference_key(
            (sim.geometry, float(cadence), float(start_phase), design), files
        )
        ref = reference_cache.load(disk_key)
        if not isinstance(ref, WalkingReference):
            ref = WalkingReference(PlanarLegs(sim), cadence, design, start_phase)
            reference_cache.store(disk_key, ref)
    else:
        ref = WalkingReference(PlanarLegs(sim), cadence, design, start_phase)
    if key is not None:
        if len(_BUILT) >= _BUILT_MAX:
            del _BUILT[next(iter(_BUILT))]
        _BUILT[key] = ref
    return ref


def load_walking_reference(
    cadence: float,
    urdf_path: str | None = None,
    start_phase: float = START_PHASE,
    design: CarriedDesign | None = None,
) -> WalkingReference:
    """Return the rig's reference, built on the rig's URDF.

    A :class:`~.biped_sim.BipedSim` gives the kinematics and is closed afterwards.
    """
    from ..resources import share_file
    from .biped_sim import BipedSim
    with BipedSim(urdf_path or share_file("urdf", "brhl_biped.urdf")) as sim:
        return walking_reference(sim, cadence, start_phase, design)


def default_belt_speed_m_s(
    cadence: float, design: CarriedDesign | None = None
) -> float:
    """Return the default belt speed at a cadence: the reference's design speed ``v_0`` (m/s).

    The stance feet of the reference roll without slipping while the pelvis moves at ``v_0`` over
    them; on a belt moving at ``v_0`` under a pelvis held in place they stand still on the belt.
    """
    return (CarriedDesign() if design is None else design).speed_m_s(cadence)
