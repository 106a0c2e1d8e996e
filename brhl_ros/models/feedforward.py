"""Inverse dynamics of the swinging leg: the hip and knee torques a reference motion needs.

The test-bed's hip is fixed in space and the foot never touches the ground, so the leg is a planar
open chain hanging from the hip: thigh, shank, foot (gravity along -z, no ground reaction). With
absolute segment angles measured counter-clockwise from -z (x anterior, z up),

    a_thigh = hip,   a_shank = hip - knee,   a_foot = hip - knee + ankle,

the segment directions ``u(a) = (sin a, -cos a)`` and ``n(a) = (cos a, sin a)`` (anterior normal),
the centre of mass of segment k is ``p_k = sum_{j<k} L_j u(a_j) + d_k u(a_k) + e_k n(a_k)`` (``d``
along, ``e`` in front of the segment axis) and its acceleration follows by differentiating twice.
The torque the parent exerts at joint i on the chain beyond it (Newton-Euler, counter-clockwise +)
is

    T_i = sum_{k >= i} [ (p_k - o_i) x m_k (pdd_k - g) + I_k add_k ],    g = (0, -9.81) m/s^2

with ``x`` the planar cross product ``u_x v_z - u_z v_x`` and ``o_i`` the joint position. Hip
flexion and ankle dorsiflexion are counter-clockwise, knee flexion clockwise, so ``tau_hip = T_1``,
``tau_knee = -T_2``, ``tau_ankle = T_3`` (each + in its joint's positive direction; Winter 2009,
ch. 5, and J. J. Craig, *Introduction to Robotics*, ch. 6 for the recursion).

Pin-knee approximation: the four-bar knee is polycentric (its instantaneous centre moves a few
centimetres over the range); this model puts a pin at the thigh's distal end (``L_thigh`` below the
hip), which is what the feedforward needs to anticipate the inertial and gravity load; the PID
corrects the rest. Segment data: ``models.leg.REFERENCE_LEG`` (the foot's centre of mass is the
centre of its box: ``length/2 - ankle_from_heel`` in front of the ankle, ``height/2`` below it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..units import G0_M_S2 as GRAVITY_MPS2  # the law's default g


@dataclass(frozen=True)
class ChainLink:
    """One rigid segment of the planar chain.

    ``length_m`` is the distance from this segment's joint to the next one (along the segment
    axis); ``com_along_m`` / ``com_normal_m`` locate the centre of mass from the joint, along the
    axis and in front of it (segment frame); ``inertia_kgm2`` is about the centre of mass.
    """

    mass_kg: float
    length_m: float
    com_along_m: float
    com_normal_m: float
    inertia_kgm2: float


def chain_from_leg(leg=None) -> tuple[ChainLink, ChainLink, ChainLink]:
    """Return the thigh, shank and foot links of a leg (default models.leg.REFERENCE_LEG)."""
    if leg is None:
        from .leg import REFERENCE_LEG as leg
    t, s, f = leg.thigh, leg.shank, leg.foot
    foot_along = getattr(f, "height_m", 0.0) / 2.0
    foot_normal = f.com_from_proximal_m - getattr(f, "ankle_from_heel_m", 0.0)
    return (
        ChainLink(t.mass_kg, t.length_m, t.com_from_proximal_m, 0.0, t.inertia_about_com_kgm2),
        ChainLink(s.mass_kg, s.length_m, s.com_from_proximal_m, 0.0, s.inertia_about_com_kgm2),
        ChainLink(f.mass_kg, 0.0, foot_along, foot_normal, f.inertia_about_com_kgm2),
    )


def chain_com_m(
    angles_rad: tuple[float, float, float], chain: tuple[ChainLink, ChainLink, ChainLink]
) -> tuple[float, float, float]:
    """Return the chain's centre of mass relative to the hip (x, z; m) and its mass (kg).

    The segments' centres of mass ``p_k`` of the module docstring, mass-weighted.
    """
    hip, knee, ankle = angles_rad
    a = (hip, hip - knee, hip - knee + ankle)
    ox = oz = sx = sz = total = 0.0
    for i, link in enumerate(chain):
        sa, ca = math.sin(a[i]), math.cos(a[i])
        d, e = link.com_along_m, link.com_normal_m
        m = link.mass_kg
        sx += m * (ox + d * sa + e * ca)
        sz += m * (oz - d * ca + e * sa)
        total += m
        ox, oz = ox + link.length_m * sa, oz - link.length_m * ca
    return sx / total, sz / total, total


def prosthesis_chain(
    thigh: ChainLink,
    shank_length_m: float,
    shank_mass_kg: float,
    shank_com_from_knee_m: float,
    foot_mass_kg: float,
    foot_length_m: float,
    foot_com_ahead_m: float,
    sole_height_m: float,
) -> tuple[ChainLink, ChainLink, ChainLink]:
    """Return a prosthetic leg as a chain: the thigh, the prosthesis as one rigid link, no foot.

    The pylon (``shank_mass_kg``, its centre of mass ``shank_com_from_knee_m`` below the knee, a
    uniform rod's inertia about it) and the static foot (``foot_mass_kg``, a uniform box
    ``foot_length_m`` long and ``sole_height_m`` high, its centre ``foot_com_ahead_m`` in front of
    the pylon's axis and half the sole height below its end) are one link below the knee; the foot
    link is massless (no ankle).
    """
    ms, cs, mf, ls = shank_mass_kg, shank_com_from_knee_m, foot_mass_kg, shank_length_m
    i_s = ms * ls * ls / 12.0
    fx, fz = foot_com_ahead_m, -(ls + 0.5 * sole_height_m)
    m = ms + mf
    cx, cz = (mf * fx) / m, (ms * -cs + mf * fz) / m
    i_f = mf * (foot_length_m**2 + sole_height_m**2) / 12.0
    inertia = i_s + ms * (cx**2 + (cz + cs) ** 2) + i_f + mf * ((fx - cx) ** 2 + (fz - cz) ** 2)
    return (thigh, ChainLink(m, ls, -cz, cx, inertia), ChainLink(1e-9, 0.0, 0.0, 0.0, 1e-12))


def leg_torques(
    angles_rad: tuple[float, float, float],
    velocities_rps: tuple[float, float, float],
    accelerations_rps2: tuple[float, float, float],
    chain: tuple[ChainLink, ChainLink, ChainLink],
    gravity_mps2: float = GRAVITY_MPS2,
) -> tuple[float, float, float]:
    """Joint torques (hip, knee, ankle; N m, + in each joint's positive sense) for a motion.

    Parameters
    ----------
    angles_rad, velocities_rps, accelerations_rps2
        (hip, knee, ankle) angle, rate and acceleration (docs/architecture.md signs).
    chain
        Thigh, shank, foot links (:func:`chain_from_leg`).
    gravity_mps2
        Magnitude of gravity along -z.
    """
    hip, knee, ankle = angles_rad
    hd, kd, ad = velocities_rps
    hdd, kdd, add = accelerations_rps2
    # absolute angles, rates, accelerations
    a = (hip, hip - knee, hip - knee + ankle)
    w = (hd, hd - kd, hd - kd + ad)
    al = (hdd, hdd - kdd, hdd - kdd + add)
    # joint positions o_i and accelerations od_i (hip fixed)
    ox, oz, oax, oaz = 0.0, 0.0, 0.0, 0.0
    joints = []
    coms = []
    for i, link in enumerate(chain):
        joints.append((ox, oz))
        sa, ca = math.sin(a[i]), math.cos(a[i])
        ux, uz, nx, nz = sa, -ca, ca, sa  # u along the segment, n its anterior normal
        # r = d u + e n; dr/da = d n - e u; d2r/da2 = -r
        d, e = link.com_along_m, link.com_normal_m
        rx, rz = d * ux + e * nx, d * uz + e * nz
        tx, tz = d * nx - e * ux, d * nz - e * uz
        ww, aa = w[i] * w[i], al[i]
        coms.append((ox + rx, oz + rz, oax + tx * aa - rx * ww, oaz + tz * aa - rz * ww))
        # next joint at L u
        L = link.length_m
        ox, oz = ox + L * ux, oz + L * uz
        oax, oaz = oax + L * (nx * aa - ux * ww), oaz + L * (nz * aa - uz * ww)
    torques = []
    for i in range(3):
        jx, jz = joints[i]
        total = 0.0
        for k in range(i, 3):
            px, pz, pax, paz = coms[k]
            m = chain[k].mass_kg
            fx, fz = m * pax, m * (paz + gravity_mps2)
            total += (px - jx) * fz - (pz - jz) * fx + chain[k].inertia_kgm2 * al[k]
        torques.append(total)
    return torques[0], -torques[1], torques[2]
