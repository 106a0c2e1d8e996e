r"""The walking rig in PyBullet: pelvis guide, both legs of the BRHL, compliant feet, force plates.

:class:`BipedSim` loads the rig (:mod:`brhl_ros.sim.biped_urdf`) with its own physics client
(DIRECT, deterministic overlapping pairs: equal inputs give equal trajectories) and steps it at
``physics_dt_s``, applying at every physics step (PyBullet clears joint torques after each step):

- ``pelvis_x``: an impedance to a set point moving at the belt speed, ``F = k (x_0 + v t - x) + c
  (v - x')``. **Treadmill**: a long static floor with the pelvis carriage moving forward at the
  belt speed. At constant speed a treadmill and level walking in a frame moving at that speed are
  mechanically the same (Galilean invariance), while PyBullet has no moving-surface primitive and a
  kinematic body given a velocity does not drag its contacts (bullet3 #1845, #1204); a belt link on
  a velocity-controlled prismatic joint would have to be re-centred under a loaded foot. The foot's
  slip is then simply its motion over the floor.
- ``pelvis_z``: a free slider carrying the body-weight support ``bws_fraction W`` and a soft
  guidance spring-damper towards the gait's own pelvis height ``z_ref(t)``
  (:attr:`BipedSim.height_profile`).
- the artificial leg: the hanging rig's actuation exactly (hip torque; the PAM pair's drive torque
  at every step with the extension bumper, split so the four-bar's cut joint carries none of it,
  :class:`~brhl_ros.sim.fourbar_knee.PamKneeDrive`; the loop closed by a point-to-point
  constraint); the ankle a PD servo at the physics rate.
- the bionic leg: hip torque; the prosthetic knee's actuator
  (:class:`~brhl_ros.sim.prosthetic_knee.ProstheticKnee`).
- the cushion heels: the spring ``F = k c + k3 c^3`` on each pad's travel and its damper ``c_d``,
  by default implicit: a velocity row of the solver towards 0 whose force is bounded by
  ``min(c_d |c'_k|, F_max)`` (``c'_k`` the pad's rate at the step's start), so its impulse only
  ever opposes the end-of-step rate and it is stable for any ``c_d h / m_pad``; the explicit law
  ``-c_d c'`` is stable only for ``c_d h / m_pad < 1`` (:class:`~.biped_settings.BipedSettings`).

**Force plates.** Per foot (sole and heel pad), the sum over its contact points of ``f_n n + s (f_1
t_1 + f_2 t_2)`` with ``s = sign((t_1 x t_2) . n)``: ``getContactPoints`` turns the normal towards
the robot, but reports the friction directions and impulses of Bullet's contact manifold as they
are, and the manifold's body order depends on the shapes (compound or not) and their creation order
(checked against the links' momentum every physics step: residual 0.4 N RMS). The reading is the
mean over the control period's physics steps (a box-car force plate: its integral is the solver's
impulse exactly); the moment is about the foot's sole origin (+ counter-clockwise in x-z, the
hip-flexion sense). The pylon's load cell is the force-torque sensor of the fixed joint between the
pylon and the prosthetic foot: its axial component, compression positive, period mean.

**Collapse.** The pelvis below ``pelvis_min_height_m`` or a knee past its range raises
:class:`Collapse` naming the time and the cause.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

from .. import topics as T
from ..errors import Collapse, ParameterError
from ..models import antagonistic
from ..models import fourbar as fb
from ..models.leg import REFERENCE_LEG
from ..units import rad_to_deg
from .biped_geometry import BipedGeometry
from .biped_settings import BipedSettings
from .engine import (
    BodyTables,
    load_urdf,
    release_motors,
    reset_engine,
    transform_point,
    urdf_file,
    zero_damping,
)
from .fourbar_knee import FourBarAssembly
from .leg_geometry import leg_geometry
from .prosthetic_knee import ProstheticKnee

#: The joints read at every physics step, in this order (URDF names).
_STEP_JOINTS = (
    "artificial_fourbar_drive",
    "artificial_fourbar_shank",
    "artificial_ankle",
    "bionic_knee",
    "artificial_heel_pad",
    "bionic_heel_pad",
    "pelvis_x",
    "pelvis_z",
    "bionic_foot_mount",  # the pylon's load cell
)
#: The joints that take a torque (or force) every physics step, in this order.
_TORQUE_JOINTS = (
    "pelvis_z",
    "artificial_hip",
    "artificial_fourbar_drive",
    "artificial_fourbar_shank",
    "artificial_ankle",
    "bionic_hip",
    "bionic_knee",
    "artificial_heel_pad",
    "bionic_heel_pad",
    "pelvis_x",
)
FOOT_LINKS = (("artificial_foot", "artificial_heel"), ("bionic_foot", "bionic_heel"))
#: The prefix of the artificial leg's URDF names (its four-bar knee's among them).
ARTIFICIAL = "artificial_"
#: The command that generates the rig's URDF (named in the errors).
URDF_COMMAND = "brhl urdf --rig biped"


class BipedState:
    """The rig after a step, filled in place (SI units; lists over the feet: artificial, bionic).

    ``position`` / ``velocity`` / ``effort``: lists in :attr:`BipedSim.joint_names` order (the
    biped's /joint_states; ``artificial_knee`` = drive + shank); ``grf``: per foot ``[Fx, Fz, My]``
    (the period's force-plate reading); ``contact`` / ``flat``: per foot; ``penetration_m``: the
    deepest contact of the period; ``support_force_n``, ``fore_aft_force_n``: the guide's forces
    (period means); ``pelvis_height_target_m``; the knee's ``knee_command``,
    ``knee_command_applied``, ``knee_torque_nm``, ``knee_power_w`` and ``pylon_load_n`` (period
    means); ``closure_error_m``.
    """

    def __init__(self, n_joints: int) -> None:
        self.time_ns = 0
        self.position = [0.0] * n_joints
        self.velocity = [0.0] * n_joints
        self.effort = [0.0] * n_joints
        self.grf = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        self.contact = [False, False]
        self.flat = [False, False]
        self.penetration_m = 0.0
        self.support_force_n = 0.0
        self.fore_aft_force_n = 0.0
        self.pelvis_height_target_m = 0.0
        self.knee_command = 0.0
        self.knee_command_applied = 0.0
        self.knee_torque_nm = 0.0
        self.knee_power_w = 0.0
        self.pylon_load_n = 0.0
        self.closure_error_m = 0.0


class BipedSim:
    """The walking rig with its own PyBullet client (module docstring).

    Parameters
    ----------
    urdf_path
        The rig's URDF (``urdf/brhl_biped.urdf``), generated from ``geometry``.
    settings
        Engine, guide, contact and actuator settings.
    geometry
        The geometry the URDF was generated from.

    Raises
    ------
    ParameterError
        If the URDF is missing or cannot be loaded, or lacks a joint or link of the rig.
    """

    def __init__(
        self,
        urdf_path: str | Path,
        settings: BipedSettings | None = None,
        geometry: BipedGeometry | None = None,
    ) -> None:
        import pybullet as p

        self._p = p
        self.settings = s = BipedSettings() if settings is None else settings
        self.geometry = g = BipedGeometry() if geometry is None else geometry
        leg = leg_geometry()
        self.leg_geometry = leg
        self.joint = antagonistic.DEFAULT_KNEE_JOINT
        self._knee = leg.knee
        pad_ratio = s.heel_damping_n_s_m * s.physics_dt_s / g.heel_pad_mass_kg
        if not s.heel_damping_implicit and pad_ratio >= 1.0:
            raise ParameterError(
                f"heel_damping_n_s_m ({s.heel_damping_n_s_m}) applied explicitly must be below "
                f"{g.heel_pad_mass_kg / s.physics_dt_s:g} N s/m (c h / m_pad = {pad_ratio:.2f} "
                "must be < 1 for a stable step); apply it implicitly (heel_damping_implicit)"
            )
        #: the URDF the rig was loaded from
        self.urdf_path = path = urdf_file(urdf_path, URDF_COMMAND)
        from .viewer import WalkView, connect

        self._cid = cid = connect(p, s.gui)
        #: the window's view (``settings.gui``), None when headless
        self.viewer: WalkView | None = None
        try:
            self._load(p, cid, path, s, g, leg)
            if s.gui:
                self.viewer = WalkView(p, cid)
        except BaseException:
            p.disconnect(physicsClientId=cid)
            raise
        self._closed = False

    # ------------------------------------------------------------------ set-up
    def _load(self, p, cid, path: Path, s: BipedSettings, g: BipedGeometry, leg) -> None:
        reset_engine(p, cid, s, contact_erp=s.contact_erp, friction_erp=s.friction_erp)
        # the floor: a static box 200 m long, its top face at z = 0
        half = (100.0, 1.0, 0.05)
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        self.floor = p.createMultiBody(
            0.0, col, -1, (95.0, 0.0, -half[2]), physicsClientId=cid
        )
        p.changeDynamics(
            self.floor, -1, lateralFriction=g.foot_lateral_friction, restitution=0.0,
            physicsClientId=cid,
        )
        self.body = body = load_urdf(p, cid, path, f"regenerate it with `{URDF_COMMAND}`")
        tables = BodyTables.read(p, cid, body)
        movable = tables.movable
        needed = set(_STEP_JOINTS) | set(_TORQUE_JOINTS) | {"artificial_hip"}
        tables.require(path, URDF_COMMAND, sorted(needed))
        self.joint_index, self.link_index = tables.joint_index, tables.link_index
        j, lk = self.joint_index, self.link_index
        zero_damping(p, cid, body)
        for foot, heel in FOOT_LINKS:
            for name in (foot, heel):
                p.changeDynamics(
                    body,
                    lk[name],
                    lateralFriction=g.foot_lateral_friction,
                    restitution=g.restitution,
                    contactStiffness=s.sole_stiffness_n_m,
                    contactDamping=s.sole_damping_n_s_m,
                    physicsClientId=cid,
                )
        release_motors(p, cid, body, movable)
        self._pitch = "pelvis_pitch" in j and p.getJointInfo(
            body, j["pelvis_pitch"], physicsClientId=cid
        )[2] != p.JOINT_FIXED
        if self._pitch:  # locked by a stiff servo (the URDF's default is a fixed joint)
            p.setJointMotorControl2(
                body, j["pelvis_pitch"], p.POSITION_CONTROL, targetPosition=0.0,
                targetVelocity=0.0, force=1.0e4, positionGain=1.0, velocityGain=1.0,
                physicsClientId=cid,
            )
        #: the artificial leg's four-bar knee: the cut joint, its closure, the drive
        self.fourbar = knee = FourBarAssembly(
            p, cid, body, j, lk, leg, s.constraint_max_force_n, ARTIFICIAL,
            closure_from_world_points=True,
        )
        loop = knee.loop_joint_index.values()
        free = [i for i in movable if i not in loop]
        self._drive_range = knee.drive_range_rad
        self.drive = knee.pam_drive(
            self.joint,
            free,
            0.0,
            (s.bumper_engage_rad, s.bumper_stiffness_nm_rad, s.bumper_damping_nm_s),
            s.physics_dt_s,
        )
        self.mass_kg = sum(
            p.getDynamicsInfo(body, i, physicsClientId=cid)[0]
            for i in range(j["pelvis_z"], p.getNumJoints(body, physicsClientId=cid))
        )
        #: the weight everything the vertical slider carries has (N)
        self.weight_n = self.mass_kg * s.gravity_m_s2
        self.knee = ProstheticKnee(s.knee, s.physics_dt_s, self._knee_inertia_lower_bound(movable))
        self._cell = j["bionic_foot_mount"]
        p.enableJointForceTorqueSensor(body, self._cell, True, physicsClientId=cid)
        self._step_idx = [j[n] for n in _STEP_JOINTS]
        self._torque_idx = [j[n] for n in _TORQUE_JOINTS]
        self._pad_idx = [j["artificial_heel_pad"], j["bionic_heel_pad"]]
        self._forces = [0.0] * len(self._torque_idx)
        names: list[str] = list(T.BIPED_JOINT_STATE_NAMES)
        if self._pitch:
            names.insert(2, T.PELVIS_PITCH)
        #: the /joint_states names, in the order of :attr:`BipedState.position`
        self.joint_names = tuple(names)
        urdf_of = {n: n for n in names}
        urdf_of[T.ARTIFICIAL_KNEE] = "artificial_fourbar_drive"  # plus the shank joint (read)
        self._read_idx = [j[urdf_of[n]] for n in names]
        self._knee_slot = names.index(T.ARTIFICIAL_KNEE)
        self._shank_idx = j["artificial_fourbar_shank"]
        self._foot_of = {lk[foot]: k for k, pair in enumerate(FOOT_LINKS) for foot in pair}
        self._heel_link = (lk["artificial_heel"], lk["bionic_heel"])
        self._foot_link = (lk["artificial_foot"], lk["bionic_foot"])
        self._sole_origin = (
            (0.0, 0.0, -g.artificial_sole_height_m),
            (0.0, 0.0, -g.bionic_sole_height_m),
        )
        ft = REFERENCE_LEG.foot
        self._toe_local = (
            (ft.length_m - ft.ankle_from_heel_m, 0.0, -g.artificial_sole_height_m
             + g.artificial_toe_rise_m),
            (ft.length_m - ft.ankle_from_heel_m, 0.0, -g.bionic_sole_height_m
             + g.bionic_toe_rise_m),
        )
        self._heel_local = (
            (-ft.ankle_from_heel_m, 0.0, -g.artificial_sole_height_m - g.heel_pad_protrusion_m),
            (-ft.ankle_from_heel_m, 0.0, -g.bionic_sole_height_m - g.heel_pad_protrusion_m),
        )
        self._flat_x = (g.artificial_toe_flat_x_m - 0.02, g.bionic_toe_flat_x_m - 0.02)
        self.state = BipedState(len(names))
        #: commands in force: hip torques (artificial, bionic; N m, + flexion), the muscles'
        #: pressures (Pa), the ankle servo's target (angle rad, rate rad/s, feedforward N m)
        self.hip_torque_nm = [0.0, 0.0]
        self.pressures_pa = (0.0, 0.0)
        self.ankle_target = (0.0, 0.0, 0.0)
        #: the pelvis height the vertical guidance pulls towards: t (s) -> (z m, dz/dt m/s)
        self.height_profile: Callable[[float], tuple[float, float]] | None = None
        #: the fore-aft guidance's set point beside the belt's steady travel: t (s) -> (m, m/s)
        self.pace_profile: Callable[[float], tuple[float, float]] | None = None
        #: external forces for the next period (perturbations): ``(link, (fx, fz))`` in N, world
        #: frame, applied at the link's centre of mass at every physics step
        self.external_forces: list[tuple[str, tuple[float, float]]] = []
        #: the belt's speed (m/s); a settings value of None leaves it 0 until the walking
        #: reference sets it (:func:`brhl_ros.loop.biped_plant.biped_plant`)
        self.belt_speed_m_s = 0.0 if s.belt_speed_m_s is None else s.belt_speed_m_s
        self._x0 = 0.0
        self.step_count = 0
        self.time_ns = 0
        self._efforts = (0.0, 0.0, 0.0, 0.0)  # the guide's x and z forces, the heel pads'
        self._step_ns = int(round(s.physics_dt_s * 1e9))
        self.max_penetration_m = 0.0

    def _knee_inertia_lower_bound(self, movable, safety: float = 0.8) -> float:
        """Return a lower bound of the bionic knee's effective inertia ``1 / (M^{-1})_{kk}``.

        The minimum over knee angles 0 .. 90 deg and hip angles -20 .. 30 deg, every other degree
        of freedom free, times ``safety`` (kg m^2).
        """
        import numpy as np

        p, cid, j = self._p, self._cid, self.joint_index
        k, h = movable.index(j["bionic_knee"]), movable.index(j["bionic_hip"])
        values = []
        for qk in (0.0, 0.5, 1.0, 1.57):
            for qh in (-0.35, 0.0, 0.5):
                q = [0.0] * len(movable)
                q[k], q[h] = qk, qh
                m = np.array(p.calculateMassMatrix(self.body, q, physicsClientId=cid))
                values.append(1.0 / np.linalg.inv(m)[k, k])
        return safety * min(values)

    # ------------------------------------------------------------------ state
    @property
    def time_s(self) -> float:
        """Return the simulation time (s)."""
        return self.step_count * self.settings.physics_dt_s

    def reset(
        self,
        pelvis_z_m: float,
        artificial: tuple[float, float, float, float, float, float],
        bionic: tuple[float, float, float, float],
        pelvis_x_m: float = 0.0,
    ) -> None:
        """Place the rig at rest on its guide at the current time.

        ``artificial`` = (hip, knee, ankle, their rates), ``bionic`` = (hip, knee, their rates)
        (rad, rad/s); the four-bar is assembled in closed form; the pelvis moves at the belt speed.

        Raises
        ------
        ParameterError
            If a value is not finite or the knee is outside the four-bar's range.
        """
        p, cid, j = self._p, self._cid, self.joint_index
        values = (pelvis_z_m, pelvis_x_m, *artificial, *bionic)
        if not all(math.isfinite(v) for v in values):
            raise ParameterError(f"initial pose ({values}) must be finite")
        hip, knee, ankle, hd, kd, ad = artificial
        drive, posterior, shank = self.fourbar.loop_states(
            knee, kd, "initial artificial knee", "the four-bar's range "
        )
        joints = {
            "pelvis_x": (pelvis_x_m, self.belt_speed_m_s),
            "pelvis_z": (pelvis_z_m, 0.0),
            "artificial_hip": (hip, hd),
            "artificial_fourbar_drive": drive,
            "artificial_fourbar_posterior": posterior,
            "artificial_fourbar_shank": shank,
            "artificial_ankle": (ankle, ad),
            "bionic_hip": (bionic[0], bionic[2]),
            "bionic_knee": (bionic[1], bionic[3]),
            "artificial_heel_pad": (0.0, 0.0),
            "bionic_heel_pad": (0.0, 0.0),
        }
        if self._pitch:
            joints["pelvis_pitch"] = (0.0, 0.0)
        for name, (q, qd) in joints.items():
            p.resetJointState(self.body, j[name], q, qd, physicsClientId=cid)
        self._x0 = pelvis_x_m - self.belt_speed_m_s * self.time_s
        self.read()

    def set_belt_speed(self, speed_m_s: float) -> None:
        """Change the belt's speed from now on (m/s, >= 0).

        The fore-aft guide's set point ``x0 + v t`` stays continuous: ``x0 <- x0 + (v - v') t``
        (set anew from the pelvis's position by :meth:`reset`), so a ramp changed every period
        does not drift it.
        """
        if not (math.isfinite(speed_m_s) and speed_m_s >= 0.0):
            raise ParameterError(f"belt speed ({speed_m_s}) must be finite and >= 0 m/s")
        self._x0 += (self.belt_speed_m_s - speed_m_s) * self.time_s
        self.belt_speed_m_s = speed_m_s

    # ------------------------------------------------------------------ stepping
    def step(self, n_steps: int) -> BipedState:
        """Advance ``n_steps`` physics steps, every actuator applied at each; return the state.

        Raises
        ------
        Collapse
            If the pelvis fell below its limit or a knee buckled past its range.
        """
        p, cid, body, s = self._p, self._cid, self.body, self.settings
        get_states, set_array, step_sim = (
            p.getJointStates,
            p.setJointMotorControlArray,
            p.stepSimulation,
        )
        contacts, torque_mode = p.getContactPoints, p.TORQUE_CONTROL
        set_motor, velocity_mode = p.setJointMotorControl2, p.VELOCITY_CONTROL
        ix, torque_idx, forces = self._step_idx, self._torque_idx, self._forces
        dt = s.physics_dt_s
        kz, cz = s.rig_z_stiffness_n_m, s.rig_z_damping_n_s_m
        f_bws = s.bws_fraction * self.weight_n
        profile, pace = self.height_profile, self.pace_profile
        hk, hk3, hc = s.heel_stiffness_n_m, s.heel_hardening_n_m3, s.heel_damping_n_s_m
        pad_implicit = s.heel_damping_implicit and hc > 0.0
        if pad_implicit:  # the pads' damper is the solver's velocity row (below)
            hc_row, hc, pad_max = hc, 0.0, s.heel_damping_max_force_n
            pad_idx, pad_zero, pad_bounds = self._pad_idx, (0.0, 0.0), [0.0, 0.0]
        kx, cx, v, x0 = s.rig_x_stiffness_n_m, s.rig_x_damping_n_s_m, self.belt_speed_m_s, self._x0
        drive_forces = self.drive.forces
        p1, p2 = self.pressures_pa
        knee = self.knee
        knee.begin_period()
        brake, bionic_knee = knee.brake, self.joint_index["bionic_knee"]
        akp, akd, amax = s.ankle_kp_nm_rad, s.ankle_kd_nm_s, s.ankle_max_torque_nm
        a_ref, ad_ref, a_ff = self.ankle_target
        forces[0] = f_bws
        forces[1], forces[5] = self.hip_torque_nm
        foot_of, floor = self._foot_of, self.floor
        acc = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        touching = [False, False]
        heel_touch = [False, False]
        front_x = [-math.inf, -math.inf]  # the foremost sole contact of each foot (world x)
        heel_links = self._heel_link
        max_pen = 0.0
        support = fore_aft = pylon = knee_torque = 0.0
        z_target = 0.0
        step = self.step_count
        pushes = self._external_forces()
        apply_force, world = p.applyExternalForce, p.WORLD_FRAME
        for _ in range(n_steps):
            drive_js, shank_js, ankle_js, knee_js, pad_a, pad_b, x_js, z_js, cell_js = get_states(
                body, ix, physicsClientId=cid
            )
            if brake:
                knee.close_step(knee_js[0], knee_js[3])
            else:
                knee.close_step(knee_js[0])
            step += 1
            t_next = step * dt
            if profile is not None and kz > 0.0:
                z_target, zd_target = profile(t_next)
                forces[0] = f_bws + kz * (z_target - z_js[0]) + cz * (zd_target - z_js[1])
            support += forces[0]
            if pace is None:
                forces[9] = kx * (x0 + v * t_next - x_js[0]) + cx * (v - x_js[1])
            else:
                dx, dv = pace(t_next)
                forces[9] = kx * (x0 + v * t_next + dx - x_js[0]) + cx * (v + dv - x_js[1])
            fore_aft += forces[9]
            ca, cb = pad_a[0], pad_b[0]
            forces[7] = -((hk + hk3 * ca * ca) * ca + hc * pad_a[1])
            forces[8] = -((hk + hk3 * cb * cb) * cb + hc * pad_b[1])
            forces[2], forces[3] = drive_forces(
                p1, p2, drive_js[0], drive_js[1], shank_js[0], shank_js[1]
            )
            ta = akp * (a_ref - ankle_js[0]) + akd * (ad_ref - ankle_js[1]) + a_ff
            forces[4] = amax if ta > amax else (-amax if ta < -amax else ta)
            forces[6] = knee.torque(knee_js[0], knee_js[1])
            knee_torque += knee.torque_nm
            pylon += cell_js[2][2]
            set_array(body, torque_idx, torque_mode, forces=forces, physicsClientId=cid)
            if pad_implicit:
                va, vb = pad_a[1], pad_b[1]
                ba, bb = hc_row * (va if va > 0.0 else -va), hc_row * (vb if vb > 0.0 else -vb)
                pad_bounds[0] = ba if ba < pad_max else pad_max
                pad_bounds[1] = bb if bb < pad_max else pad_max
                set_array(
                    body, pad_idx, velocity_mode, targetVelocities=pad_zero, forces=pad_bounds,
                    physicsClientId=cid,
                )
            if brake:
                set_motor(
                    body, bionic_knee, velocity_mode, targetVelocity=0.0,
                    force=knee.brake_bound_nm(knee_js[1]), physicsClientId=cid,
                )
            for link, force, at in pushes:  # PyBullet clears external forces after each step
                apply_force(body, link, force, at, world, physicsClientId=cid)
            step_sim(physicsClientId=cid)
            for c in contacts(body, floor, physicsClientId=cid):
                k = foot_of.get(c[3])
                if k is None:
                    continue
                n, fn = c[7], c[9]
                t1, f1, t2, f2 = c[11], c[10], c[13], c[12]
                if (
                    (t1[1] * t2[2] - t1[2] * t2[1]) * n[0]
                    + (t1[2] * t2[0] - t1[0] * t2[2]) * n[1]
                    + (t1[0] * t2[1] - t1[1] * t2[0]) * n[2]
                ) < 0.0:
                    f1, f2 = -f1, -f2
                fx = fn * n[0] + f1 * t1[0] + f2 * t2[0]
                fz = fn * n[2] + f1 * t1[2] + f2 * t2[2]
                pa = c[5]
                a = acc[k]
                a[0] += fx
                a[1] += fz
                a[2] += fz * pa[0] - fx * pa[2]
                touching[k] = True
                if c[3] == heel_links[k]:
                    heel_touch[k] = True
                elif pa[0] > front_x[k]:
                    front_x[k] = pa[0]
                if c[8] < max_pen:
                    max_pen = c[8]
        self.step_count = step
        self.time_ns += n_steps * self._step_ns
        joint_js = get_states(body, (bionic_knee,), physicsClientId=cid)[0]
        knee.close_step(joint_js[0], joint_js[3] if brake else None)
        st = self.state
        st.support_force_n = support / n_steps
        st.fore_aft_force_n = fore_aft / n_steps
        st.pelvis_height_target_m = z_target
        st.pylon_load_n = -pylon / n_steps
        st.knee_command = knee.command
        st.knee_command_applied = knee.command_applied
        st.knee_torque_nm = knee_torque / n_steps
        st.knee_power_w = knee.work_j / (n_steps * dt)
        st.penetration_m = -max_pen
        if -max_pen > self.max_penetration_m:
            self.max_penetration_m = -max_pen
        origins = self._feet_forces(acc, n_steps)
        for k in (0, 1):
            st.contact[k] = touching[k]
            # flat: the heel pad and the sole in front of the toe rocker's start both touch
            st.flat[k] = heel_touch[k] and front_x[k] - origins[k][0] > self._flat_x[k]
        self._efforts = (forces[9], forces[0], forces[7], forces[8])
        self.read()
        self._check_collapse()
        return st

    def _external_forces(self) -> list[tuple[int, tuple[float, float, float], tuple]]:
        """Return this period's external forces as ``(link, force, world point)``.

        The point is the link's centre of mass at the period's start (a link moves a few mm in a
        control period).
        """
        out = []
        for name, (fx, fz) in self.external_forces:
            link = self.link_index[name]
            com = self._p.getLinkState(self.body, link, physicsClientId=self._cid)[0]
            out.append((link, (fx, 0.0, fz), com))
        return out

    def _feet_forces(self, acc, n_steps: int) -> list[tuple[float, float, float]]:
        """Turn the period's summed contact forces into each foot's force-plate reading.

        Returns each foot's frame origin (world, m).
        """
        p, cid = self._p, self._cid
        links = p.getLinkStates(
            self.body, self._foot_link, computeForwardKinematics=1, physicsClientId=cid
        )
        for k in (0, 1):
            fx, fz, m0 = (a / n_steps for a in acc[k])
            o = transform_point(links[k][4], links[k][5], self._sole_origin[k])
            g = self.state.grf[k]
            g[0], g[1] = fx, fz
            g[2] = m0 - (fz * o[0] - fx * o[2])  # about the sole origin: M_o = M_0 - o x F
        return [links[0][4], links[1][4]]

    def read(self) -> BipedState:
        """Fill :attr:`state`'s joint arrays and the closure error from the engine."""
        p, cid, st = self._p, self._cid, self.state
        js = p.getJointStates(self.body, self._read_idx, physicsClientId=cid)
        pos, vel, eff = st.position, st.velocity, st.effort
        for k, j in enumerate(js):
            pos[k], vel[k] = j[0], j[1]
        shank = p.getJointState(self.body, self._shank_idx, physicsClientId=cid)
        k = self._knee_slot
        theta = pos[k]
        pos[k] += shank[0]
        vel[k] += shank[1]
        lo, hi = self._drive_range
        ratio = fb.knee_angle_derivative(min(max(theta, lo), hi), self._knee)
        # efforts: what the plant applied (N, N m), the knee's the muscles' knee-equivalent torque
        applied: dict[str, float] = dict(zip(self._effort_names, self._effort_values()))
        applied[T.ARTIFICIAL_KNEE] = self.drive.torque_nm / ratio if ratio else 0.0
        for i, name in enumerate(self.joint_names):
            eff[i] = applied.get(name, 0.0)
        st.time_ns = self.time_ns
        st.closure_error_m = self.closure_error_m()
        return st

    _effort_names = (
        T.PELVIS_X,
        T.PELVIS_Z,
        T.ARTIFICIAL_HEEL_PAD,
        T.BIONIC_HEEL_PAD,
        T.ARTIFICIAL_HIP,
        T.BIONIC_HIP,
        T.ARTIFICIAL_ANKLE,
        T.BIONIC_KNEE,
        T.ARTIFICIAL_FOURBAR_DRIVE,
    )

    def _effort_values(self) -> tuple[float, ...]:
        forces = self._forces
        return (
            *self._efforts,
            forces[1],
            forces[5],
            forces[4],
            self.knee.torque_nm,
            self.drive.torque_nm,
        )

    def _check_collapse(self) -> None:
        st, names, s = self.state, self.joint_names, self.settings
        z = st.position[names.index(T.PELVIS_Z)]
        t = self.time_s
        if z < s.pelvis_min_height_m:
            raise Collapse(
                f"t = {t:.3f} s: the pelvis fell to {z:.3f} m, below {s.pelvis_min_height_m:.3f} m"
            )
        bk = st.position[names.index(T.BIONIC_KNEE)]
        if bk > self.geometry.bionic_knee_range_rad[1]:
            raise Collapse(f"t = {t:.3f} s: the bionic knee buckled to {rad_to_deg(bk):.1f} deg")
        ak = st.position[names.index(T.ARTIFICIAL_KNEE)]
        if ak > s.artificial_knee_max_rad:
            raise Collapse(
                f"t = {t:.3f} s: the artificial knee buckled to {rad_to_deg(ak):.1f} deg"
            )

    # ------------------------------------------------------------------ read-outs
    def link_pose(self, link: str):
        """Return a link frame's world position and orientation (quaternion x, y, z, w)."""
        ls = self._p.getLinkState(
            self.body, self.link_index[link], computeForwardKinematics=1, physicsClientId=self._cid
        )
        return ls[4], ls[5]

    def point_world(self, link: str, local) -> tuple[float, float, float]:
        """Return the world position of a point given in a link's frame (m)."""
        pos, orn = self.link_pose(link)
        return transform_point(pos, orn, local)

    def feet_points(self) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """Return each foot's heel and toe in world coordinates (m), artificial then bionic."""
        p, cid = self._p, self._cid
        links = p.getLinkStates(
            self.body, self._foot_link, computeForwardKinematics=1, physicsClientId=cid
        )
        return [
            (
                transform_point(links[k][4], links[k][5], self._heel_local[k]),
                transform_point(links[k][4], links[k][5], self._toe_local[k]),
            )
            for k in (0, 1)
        ]

    def skeleton(self) -> dict[str, list[tuple[float, float, float]]]:
        """Return the rig drawn as polylines (world, m) and each loaded foot's force.

        ``artificial_leg`` and ``bionic_leg``: hip, knee, ankle (the pylon's end), heel, toe;
        ``pelvis``: the pelvis origin; ``grf_<leg>``: [centre of pressure, the force (N)] while the
        foot carries more than 1 N, else empty.
        """
        lt = REFERENCE_LEG.thigh.length_m
        feet = self.feet_points()
        out: dict[str, list[tuple[float, float, float]]] = {
            "pelvis": [self.point_world("artificial_thigh", (0.0, -0.1, 0.0))]
        }
        for k, leg in enumerate(("artificial", "bionic")):
            ankle = self.point_world(
                f"{leg}_foot", (0.0, 0.0, 0.0)
            )
            out[f"{leg}_leg"] = [
                self.point_world(f"{leg}_thigh", (0.0, 0.0, 0.0)),
                self.point_world(f"{leg}_thigh", (0.0, 0.0, -lt)),
                ankle,
                feet[k][0],
                feet[k][1],
            ]
            fx, fz, my = self.state.grf[k]
            if fz > 1.0:
                o = self.point_world(f"{leg}_foot", self._sole_origin[k])
                out[f"grf_{leg}"] = [(o[0] + my / fz, o[1], o[2]), (fx, 0.0, fz)]
            else:
                out[f"grf_{leg}"] = []
        return out

    def closure_error_m(self) -> float:
        """Return the distance (m) between the four-bar cut joint's two points."""
        return self.fourbar.closure_error_m()

    @property
    def client_id(self) -> int:
        """Return the PyBullet physics client's id (for rendering or inspection)."""
        return self._cid

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if not self._closed:
            self._closed = True
            try:
                self._p.disconnect(physicsClientId=self._cid)
            except Exception:  # already gone
                pass

    def __enter__(self) -> "BipedSim":
        """Return the simulation (closed on leaving the block)."""
        return self

    def __exit__(self, *exc) -> None:
        """Close the simulation."""
        self.close()
