r"""The leg in PyBullet: torque-driven hip, PAM-driven four-bar knee, closed loop, no ROS.

:class:`LegSim` loads the generated URDF (:mod:`brhl_ros.sim.urdf_gen`) with its own physics client
(several can live in one process), closes the four-bar loop with a point-to-point constraint at the
cut joint and steps the multibody at ``physics_dt_s``.

Actuation, applied at every physics step (PyBullet clears joint torques after each step):

- hip: the commanded torque (an ideal motor), ``TORQUE_CONTROL``;
- knee: the antagonistic PAM pair on the sprocket. Each step reads the drive-shaft angle ``theta``
  and rate, and applies the drive torque of :func:`brhl_ros.models.antagonistic.joint_torque`
  (contractions ``e = e0 +- r theta / L0``, forces from :func:`brhl_ros.models.pam.force` at the
  muscles' current pressures, ``T = r (F_flexor - F_extensor)``) on ``fourbar_drive``; the force
  therefore follows the angle between control updates;
- ankle (``ankle_mode``): ``locked`` at neutral or ``gait`` (a stiff position servo, PyBullet's
  ``POSITION_CONTROL`` with a torque bound), or ``torque`` (a commanded torque);
- the knee's extension bumper (:func:`bumper_torque_nm`): an elastomer stop between thigh and shank
  that engages :attr:`SimSettings.bumper_engage_rad` before full extension, a unilateral
  spring-damper on the knee angle (evaluated one physics step ahead) whose drive-shaft equivalent
  ``T_b d knee / d theta`` (virtual work) is added to the muscles' torque. The URDF limit of
  ``fourbar_drive`` at 0 stays as a backstop only.

The drive-shaft torque is applied as the split generalised force over ``fourbar_drive`` and
``fourbar_shank`` that needs no force in the cut joint (:mod:`brhl_ros.sim.fourbar_knee`,
:attr:`SimSettings.split_drive_torque`), so that a loaded stop or an impact does not open the loop.

Physics settings and why:

- PyBullet's default velocity motors are switched off (``VELOCITY_CONTROL``, force 0), and the
  default link and joint damping removed (``linearDamping = angularDamping = jointDamping = 0``),
  so the leg is a lossless multibody unless :attr:`SimSettings.drive_damping_nm_s` adds a
  documented viscous torque on the drive shaft.
- The cut joint is a ``JOINT_POINT2POINT`` constraint. PyBullet holds it only through the global
  ``erp`` (error reduction per step) and the solver iterations; its ``maxForce`` is converted into
  an impulse bound per step, so it is set far above any loop force
  (:attr:`SimSettings.constraint_max_force_n`). The bars are light next to the shank, so the
  constraint's rows are ill-conditioned and plain projected Gauss-Seidel converges slowly: with 50
  iterations and ``erp`` 0.2 the loop opens by a few tenths of a millimetre in gait; ``erp`` 1 (the
  whole position error corrected each step) and 3 inner iterations per constraint
  (``numNonContactInnerIterations``) close it to micrometres (docs/plant.md has the numbers).
- ``URDF_USE_INERTIA_FROM_FILE``: the URDF's inertias, not ones guessed from the collision shapes.

Angles: ``knee = fourbar_drive + fourbar_shank`` (thigh-shank flexion); the knee-equivalent PAM
torque is ``T_knee = T_drive / (d knee / d theta)`` (virtual work,
:func:`brhl_ros.models.fourbar.knee_angle_derivative`).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from ..errors import ParameterError
from ..models import antagonistic
from ..models import fourbar as fb
from ..models.bumper import bumper_torque_nm
from .engine import (
    BodyTables,
    load_urdf,
    release_motors,
    reset_engine,
    rotate,
    urdf_file,
    zero_damping,
)
from .fourbar_knee import CUT_LINKS, FourBarAssembly
from .settings import SimSettings
from .leg_geometry import LegGeometry, leg_geometry

#: Revolute joints in the order of :attr:`LegState.joint_position_rad` (the URDF names).
SIM_JOINTS = ("hip", "fourbar_drive", "fourbar_posterior", "fourbar_shank", "ankle")
_HIP, _DRIVE, _POST, _SHANK, _ANKLE = range(5)
#: The command that generates the leg's URDF (named in the errors).
URDF_COMMAND = "brhl urdf"


class LegState:
    """The leg's state after a step: the simulation fills one instance in place (no allocation).

    Attributes (SI units): ``time_ns``; ``position_rad``, ``velocity_rad_s``, ``effort_nm``: lists
    in :data:`SIM_JOINTS` order; ``knee_rad``, ``knee_rate_rad_s``, ``knee_torque_nm``
    (thigh-shank); ``pressure_pa``, ``contraction``, ``force_n``: (flexor, extensor) lists;
    ``drive_torque_nm`` (the muscles' and the damping's); ``bumper_torque_nm`` (the extension
    bumper's knee torque at this state); ``closure_error_m``.
    """

    __slots__ = (
        "time_ns",
        "position_rad",
        "velocity_rad_s",
        "effort_nm",
        "knee_rad",
        "knee_rate_rad_s",
        "knee_torque_nm",
        "pressure_pa",
        "contraction",
        "force_n",
        "drive_torque_nm",
        "bumper_torque_nm",
        "closure_error_m",
    )

    def __init__(self) -> None:
        self.time_ns = 0
        self.position_rad = [0.0] * len(SIM_JOINTS)
        self.velocity_rad_s = [0.0] * len(SIM_JOINTS)
        self.effort_nm = [0.0] * len(SIM_JOINTS)
        self.knee_rad = 0.0
        self.knee_rate_rad_s = 0.0
        self.knee_torque_nm = 0.0
        self.pressure_pa = [0.0, 0.0]
        self.contraction = [0.0, 0.0]
        self.force_n = [0.0, 0.0]
        self.drive_torque_nm = 0.0
        self.bumper_torque_nm = 0.0
        self.closure_error_m = 0.0


class LegSim:
    """One simulated leg with its own PyBullet client.

    Parameters
    ----------
    urdf_path
        The leg's URDF (``urdf/brhl_leg.urdf``), generated from ``geometry``.
    settings
        Engine and actuator settings.
    geometry
        The geometry the URDF was generated from (default
        :func:`brhl_ros.sim.urdf_gen.leg_geometry`): it gives the cut joint's points and the
        four-bar model.
    joint
        The antagonistic PAM joint on the drive shaft (default
        ``antagonistic.DEFAULT_KNEE_JOINT``).

    Raises
    ------
    ParameterError
        If the URDF is missing, unreadable, lacks one of the leg's joints or links, or does not
        match the four-bar model (a stale file).
    """

    def __init__(
        self,
        urdf_path: str | Path,
        settings: SimSettings | None = None,
        geometry: LegGeometry | None = None,
        joint=None,
    ) -> None:
        import pybullet as p

        self._p = p
        self.settings = s = SimSettings() if settings is None else settings
        self.geometry = g = leg_geometry() if geometry is None else geometry
        self.joint = antagonistic.DEFAULT_KNEE_JOINT if joint is None else joint
        self._joint_torque = antagonistic.joint_torque
        self._knee_params = g.knee
        path = urdf_file(urdf_path, URDF_COMMAND)
        from .viewer import HANGING_VIEW, connect, frame

        self._cid = cid = connect(p, s.gui)
        try:
            reset_engine(p, cid, s)
            self.body = body = load_urdf(
                p,
                cid,
                path,
                f"not a valid URDF; regenerate it with `{URDF_COMMAND} --out {path}`",
                base_position_m=(0.0, 0.0, s.hip_height_m),
            )
            tables = BodyTables.read(p, cid, body)
            tables.require(path, URDF_COMMAND, SIM_JOINTS, CUT_LINKS)
            joints = tables.joint_index
            self.joint_index = {n: joints[n] for n in SIM_JOINTS}
            self.link_index = tables.link_index
            if s.gui:  # the leg framed from its side, the debug panels off
                frame(p, cid, replace(HANGING_VIEW, target_m=(0.0, 0.0, s.hip_height_m - 0.45)))
            self._idx = [joints[n] for n in SIM_JOINTS]
            zero_damping(p, cid, body)
            release_motors(p, cid, body, self._idx)
            #: the four-bar knee: the cut joint, its closure, the drive
            self.fourbar = knee = FourBarAssembly(
                p, cid, body, self.joint_index, self.link_index, g, s.constraint_max_force_n
            )
            self.constraint_id = knee.constraint_id
            knee.check_closure(path, URDF_COMMAND)  # every joint at 0: the points must coincide
        except BaseException:
            p.disconnect(physicsClientId=cid)
            raise
        self._closed = False
        self._step_ns = int(round(s.physics_dt_s * 1e9))
        self.time_ns = 0
        self._hip_torque = 0.0
        self._ankle_torque = 0.0
        self._p_flexor = 0.0
        self._p_extensor = 0.0
        self._drive_held = False
        self._ankle_target = (0.0, 0.0)
        self._drive_range = self.fourbar.drive_range_rad
        self._bumper = (s.bumper_engage_rad, s.bumper_stiffness_nm_rad, s.bumper_damping_nm_s)
        free = None
        if s.split_drive_torque:
            # a servo-held ankle moves with the shank (its servo supplies its share)
            free = [self._idx[_HIP]] + ([self._idx[_ANKLE]] if s.ankle_mode == "torque" else [])
        self.drive = self.fourbar.pam_drive(
            self.joint, free, s.drive_damping_nm_s, self._bumper, s.physics_dt_s
        )
        self.state = LegState()
        self._configure_motors()
        self.reset()

    # ------------------------------------------------------------------ set-up helpers
    def _configure_motors(self) -> None:
        """Which joints take a torque each step, and the ankle's servo."""
        p, s = self._p, self.settings
        idx = [self._idx[_HIP]]
        if not self._drive_held:
            idx += [self._idx[_DRIVE], self._idx[_SHANK]]
        if s.ankle_mode == "torque":
            idx.append(self._idx[_ANKLE])
            p.setJointMotorControl2(
                self.body,
                self._idx[_ANKLE],
                p.VELOCITY_CONTROL,
                force=0.0,
                physicsClientId=self._cid,
            )
        else:
            self._servo_ankle()
        self._torque_idx = idx
        self._forces = [0.0] * len(idx)

    def _servo_ankle(self) -> None:
        p, s = self._p, self.settings
        angle, rate = self._ankle_target
        p.setJointMotorControl2(
            self.body,
            self._idx[_ANKLE],
            p.POSITION_CONTROL,
            targetPosition=angle,
            targetVelocity=rate,
            force=s.ankle_servo_max_torque_nm,
            positionGain=s.ankle_servo_position_gain,
            velocityGain=s.ankle_servo_velocity_gain,
            physicsClientId=self._cid,
        )

    # ------------------------------------------------------------------ commands
    def reset(
        self,
        hip_rad: float = 0.0,
        knee_rad: float = 0.0,
        ankle_rad: float = 0.0,
        hip_rate_rad_s: float = 0.0,
        knee_rate_rad_s: float = 0.0,
        ankle_rate_rad_s: float = 0.0,
        time_ns: int = 0,
    ) -> None:
        """Place the leg at (hip, knee, ankle) with the four-bar assembled (closed-form solution).

        Raises
        ------
        ParameterError
            If the knee angle is outside the four-bar's range (the linkage cannot assemble).
        """
        p, cid = self._p, self._cid
        for name, value in (
            ("hip_rad", hip_rad),
            ("knee_rad", knee_rad),
            ("ankle_rad", ankle_rad),
            ("hip_rate_rad_s", hip_rate_rad_s),
            ("knee_rate_rad_s", knee_rate_rad_s),
            ("ankle_rate_rad_s", ankle_rate_rad_s),
        ):
            if not math.isfinite(value):
                raise ParameterError(f"initial {name} ({value}) must be finite")
        drive, posterior, shank = self.fourbar.loop_states(
            knee_rad, knee_rate_rad_s, "initial knee angle"
        )
        hip, ankle = (hip_rad, hip_rate_rad_s), (ankle_rad, ankle_rate_rad_s)
        for i, (q, qd) in zip(self._idx, (hip, drive, posterior, shank, ankle)):
            p.resetJointState(self.body, i, q, qd, physicsClientId=cid)
        self.time_ns = int(time_ns)
        self.read()

    def set_hip_torque(self, torque_nm: float) -> None:
        """Hip torque (N m, + flexion) applied from the next step on."""
        self._hip_torque = torque_nm

    def set_pressures(self, flexor_pa: float, extensor_pa: float) -> None:
        """Set the muscles' gauge pressures (Pa) from the next step on."""
        self._p_flexor = flexor_pa
        self._p_extensor = extensor_pa

    def set_ankle_torque(self, torque_nm: float) -> None:
        """Ankle torque (N m, + dorsiflexion) in ``ankle_mode`` ``torque``."""
        self._ankle_torque = torque_nm

    def set_ankle_target(self, angle_rad: float, rate_rad_s: float = 0.0) -> None:
        """Target of the ankle's servo in ``ankle_mode`` ``gait`` (``locked`` keeps neutral)."""
        if self.settings.ankle_mode == "gait":
            self._ankle_target = (angle_rad, rate_rad_s)
            self._servo_ankle()

    def hold_drive(self, angle_rad: float | None, max_torque_nm: float = 1000.0) -> None:
        """Hold the drive shaft at ``angle_rad`` with a stiff servo instead of the muscles.

        ``angle_rad`` None hands the shaft back to the muscles. For kinematic checks (knee held
        straight, a swept knee); neither the muscles' torque nor the extension bumper's is applied
        while the shaft is held (the servo holds the knee where it is told).
        """
        p = self._p
        i = self._idx[_DRIVE]
        if angle_rad is None:
            p.setJointMotorControl2(
                self.body, i, p.VELOCITY_CONTROL, force=0.0, physicsClientId=self._cid
            )
            self._drive_held = False
        else:
            p.setJointMotorControl2(
                self.body,
                i,
                p.POSITION_CONTROL,
                targetPosition=angle_rad,
                targetVelocity=0.0,
                force=max_torque_nm,
                positionGain=0.2,
                velocityGain=1.0,
                physicsClientId=self._cid,
            )
            self._drive_held = True
        self._configure_motors()

    # ------------------------------------------------------------------ stepping
    def step(self, n_steps: int = 1) -> LegState:
        """Advance ``n_steps`` physics steps, actuating at each; return the (shared) state."""
        p, cid, body = self._p, self._cid, self.body
        get_states, set_array, step_sim = (
            p.getJointStates,
            p.setJointMotorControlArray,
            p.stepSimulation,
        )
        torque_mode = p.TORQUE_CONTROL
        knee_joints = (self._idx[_DRIVE], self._idx[_SHANK])
        forces, torque_idx = self._forces, self._torque_idx
        drive_forces = self.drive.forces
        p1, p2 = self._p_flexor, self._p_extensor
        forces[0] = self._hip_torque
        pam = not self._drive_held
        if self.settings.ankle_mode == "torque":
            forces[-1] = self._ankle_torque
        for _ in range(n_steps):
            if pam:
                drive_js, shank_js = get_states(body, knee_joints, physicsClientId=cid)
                forces[1], forces[2] = drive_forces(
                    p1, p2, drive_js[0], drive_js[1], shank_js[0], shank_js[1]
                )
            set_array(body, torque_idx, torque_mode, forces=forces, physicsClientId=cid)
            step_sim(physicsClientId=cid)
        self.time_ns += n_steps * self._step_ns
        return self.read()

    def read(self) -> LegState:
        """Fill :attr:`state` from the engine (joint states, muscles, loop closure); return it."""
        p, cid, st, kp = self._p, self._cid, self.state, self._knee_params
        js = p.getJointStates(self.body, self._idx, physicsClientId=cid)
        pos, vel, eff = st.position_rad, st.velocity_rad_s, st.effort_nm
        for k in range(5):
            pos[k] = js[k][0]
            vel[k] = js[k][1]
        theta, rate = pos[_DRIVE], vel[_DRIVE]
        st.time_ns = self.time_ns
        st.knee_rad = pos[_DRIVE] + pos[_SHANK]
        st.knee_rate_rad_s = vel[_DRIVE] + vel[_SHANK]
        joint = self.joint
        p1, p2 = self._p_flexor, self._p_extensor
        e1, e2 = antagonistic.contractions(theta, joint)
        f1, f2 = antagonistic.muscle_forces(p1, p2, theta, rate, joint)
        if self._drive_held:
            drive_torque = js[_DRIVE][3]
        else:
            drive_torque = joint.radius_m * (f1 - f2) - self.settings.drive_damping_nm_s * rate
        st.pressure_pa[0], st.pressure_pa[1] = p1, p2
        st.contraction[0], st.contraction[1] = e1, e2
        st.force_n[0], st.force_n[1] = f1, f2
        st.drive_torque_nm = drive_torque
        st.bumper_torque_nm = (
            0.0
            if self._drive_held
            else bumper_torque_nm(
                st.knee_rad, st.knee_rate_rad_s, *self._bumper, self.settings.physics_dt_s
            )
        )
        lo, hi = self._drive_range
        ratio = fb.knee_angle_derivative(
            min(max(theta, lo), hi), kp
        )  # the model's range (a stop yields a little)
        st.knee_torque_nm = drive_torque / ratio if ratio != 0.0 else 0.0
        eff[_HIP] = self._hip_torque
        eff[_DRIVE] = drive_torque
        eff[_POST] = 0.0
        eff[_SHANK] = 0.0
        eff[_ANKLE] = self._ankle_torque if self.settings.ankle_mode == "torque" else js[_ANKLE][3]
        st.closure_error_m = self.closure_error_m()
        return st

    def closure_error_m(self) -> float:
        """Return the distance (m) between the cut joint's two points.

        They are the posterior bar's tip and the shank's pivot D.
        """
        return self.fourbar.closure_error_m()

    def mechanical_energy_j(self) -> float:
        """Kinetic + gravitational energy (J) of the moving links, from the engine's link states.

        ``E = sum_i (m_i v_i^2 / 2 + w_i . I_i w_i / 2 + m_i g z_i)`` with ``v_i``, ``w_i`` the
        centre-of-mass velocity and angular velocity and ``I_i`` the principal inertia in the
        link's inertial frame.
        """
        p, cid, body = self._p, self._cid, self.body
        g = self.settings.gravity_m_s2
        energy = 0.0
        for link in range(p.getNumJoints(body, physicsClientId=cid)):
            info = p.getDynamicsInfo(body, link, physicsClientId=cid)
            mass, inertia = info[0], info[2]
            ls = p.getLinkState(
                body, link, computeLinkVelocity=1, computeForwardKinematics=1, physicsClientId=cid
            )
            com, orn, v, w = ls[0], ls[1], ls[6], ls[7]
            # angular velocity in the principal frame: rotate by the inverse orientation
            wl = rotate((-orn[0], -orn[1], -orn[2], orn[3]), w)
            energy += 0.5 * mass * (v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
            energy += 0.5 * (
                inertia[0] * wl[0] ** 2 + inertia[1] * wl[1] ** 2 + inertia[2] * wl[2] ** 2
            )
            energy += mass * g * com[2]
        return energy

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if not self._closed:
            self._closed = True
            try:
                self._p.disconnect(physicsClientId=self._cid)
            except Exception:  # already gone (GUI window closed)
                pass

    def __enter__(self) -> "LegSim":
        """Return this simulation, for a ``with`` block."""
        return self

    def __exit__(self, *exc) -> None:
        """Close the simulation at the end of a ``with`` block."""
        self.close()
