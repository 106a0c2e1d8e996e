r"""The PAM-driven four-bar knee in a PyBullet tree: per-step generalised forces and their split.

A URDF is a tree, so the four-bar loop is cut (at the posterior bar - shank pivot) and closed by a
point-to-point constraint. In the tree the shank hangs from the anterior bar, so a torque on
``fourbar_drive`` alone would reach the shank through the cut joint: the solver's loop rows would
carry the whole torque, and near full extension (where ``d knee / d theta`` is smallest and the
rows are worst conditioned) a loaded stop or an impact opens the loop by tenths of a millimetre.

On the closed loop every generalised force ``Q`` with the same virtual work
``S^T Q = S^T e_drive T`` (``S`` the loop's velocity basis: the knee and every independent degree
of freedom) moves the mechanism the same way; they differ only in the force the cut joint must
carry. The drive torque ``T`` is applied as

.. math::

    Q_{drive} = T\,(1 + \beta\,(1 - r)), \qquad Q_{shank} = T\,\beta,
    \qquad r = \frac{d\,knee}{d\theta}

(exact for every ``beta``), with ``beta(theta)`` the shank share of
``Q = M S (S^T M S)^{-1} S^T e_{drive}`` (``M`` the tree's mass matrix, ``calculateMassMatrix``):
the split that needs no cut-joint force at all, tabulated once over the drive range
(:func:`drive_split`).

:class:`PamKneeDrive` computes, per physics step, the drive-shaft torque of the antagonistic muscle
pair at the muscles' pressures and the drive's angle and rate
(:func:`brhl_ros.models.antagonistic.joint_torque`), an optional viscous damping, the extension
bumper's drive equivalent ``T_b r`` (virtual work; :func:`brhl_ros.models.bumper.bumper_torque_nm`,
evaluated one step ahead), and returns the split.

:class:`FourBarAssembly` is the knee in a rig's multibody, found by its URDF names (the hanging
leg's plain ``fourbar_drive`` ..., the walking rig's ``artificial_fourbar_drive`` ...): the cut
joint's constraint, its closure error and check, the loop's joint states at a knee angle, and the
rig's :class:`PamKneeDrive`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from ..errors import ParameterError
from ..models import antagonistic
from ..models import fourbar as fb
from ..models.bumper import bumper_torque_nm
from ..units import rad_to_deg
from .engine import rotate, transform_point
from .leg_geometry import LegGeometry

#: Grid step of the tabulated drive-torque split ``beta(theta)``.
SPLIT_STEP_RAD = math.radians(0.5)
#: The loop's own joints (URDF names without a prefix): the drive, the posterior bar, the shank.
LOOP_JOINTS = ("fourbar_drive", "fourbar_posterior", "fourbar_shank")
#: The links the cut joint joins (URDF names without a prefix).
CUT_LINKS = ("posterior_bar", "shank")
#: The largest distance between the cut joint's points at full extension of a URDF that matches
#: the four-bar model (m).
CLOSURE_TOLERANCE_M = 1e-6


@dataclass(frozen=True)
class DriveSplit:
    """``beta(theta)`` tabulated on a uniform grid over the drive range (linear interpolation)."""

    lo_rad: float
    hi_rad: float
    inv_step: float
    betas: tuple[float, ...]

    def beta(self, theta_rad: float) -> float:
        """Return the shank share at a drive angle (clamped to the tabulated range)."""
        th = self.lo_rad if theta_rad < self.lo_rad else min(theta_rad, self.hi_rad)
        x = (th - self.lo_rad) * self.inv_step
        i = min(int(x), len(self.betas) - 2)
        return self.betas[i] + (x - i) * (self.betas[i + 1] - self.betas[i])


def drive_split(
    p,
    client_id: int,
    body: int,
    loop_joint_index: Mapping[str, int],
    independent_joint_index: Sequence[int],
    drive_range_rad: tuple[float, float],
    knee: fb.FourBarParams,
) -> DriveSplit:
    """Tabulate ``beta(theta)`` from the engine's mass matrix at the assembled loop.

    Parameters
    ----------
    p, client_id, body
        The pybullet module, the physics client and the multibody holding the knee.
    loop_joint_index
        Joint index of each of :data:`LOOP_JOINTS` in ``body``.
    independent_joint_index
        Joint indices of every other degree of freedom that moves independently of the knee (the
        hip; a torque-driven ankle; a walking rig's pelvis and other leg). A servo-held joint is
        left out: its servo supplies its share.
    drive_range_rad
        The drive's range (the knee's range through the four-bar).
    knee
        The four-bar linkage.

    Notes
    -----
    ``S`` has the knee column (``theta' = 1/r``, ``fourbar_posterior' = (d post/d theta)/r``,
    ``fourbar_shank' = 1 - 1/r``: :func:`brhl_ros.models.fourbar.posterior_angle_derivative`) and
    one unit column per independent joint; every other joint is at 0 (the tree's inertia as seen by
    the knee depends little on them).
    """
    import numpy as np

    lo, hi = drive_range_rad
    n = max(2, int(math.ceil((hi - lo) / SPLIT_STEP_RAD)) + 1)
    step = (hi - lo) / (n - 1)
    dofs = [
        i
        for i in range(p.getNumJoints(body, physicsClientId=client_id))
        if p.getJointInfo(body, i, physicsClientId=client_id)[3] >= 0
    ]  # movable joints, in DOF order
    col = {name: dofs.index(loop_joint_index[name]) for name in LOOP_JOINTS}
    free = [dofs.index(j) for j in independent_joint_index]
    betas = []
    for j in range(n):
        theta = lo + j * step
        sol = fb.solve(theta, knee)
        ratio = fb.knee_angle_derivative(theta, knee)
        q = [0.0] * len(dofs)
        q[col["fourbar_drive"]], q[col["fourbar_shank"]] = theta, float(sol.fourbar_shank)
        q[col["fourbar_posterior"]] = float(sol.fourbar_posterior)
        mass = np.array(p.calculateMassMatrix(body, q, physicsClientId=client_id))
        basis = np.zeros((len(dofs), 1 + len(free)))
        basis[col["fourbar_drive"], 0] = 1.0 / ratio
        basis[col["fourbar_posterior"], 0] = fb.posterior_angle_derivative(theta, knee) / ratio
        basis[col["fourbar_shank"], 0] = 1.0 - 1.0 / ratio
        for k, c in enumerate(free):
            basis[c, 1 + k] = 1.0
        unit = np.zeros(len(dofs))
        unit[col["fourbar_drive"]] = 1.0
        force = mass @ basis @ np.linalg.solve(basis.T @ mass @ basis, basis.T @ unit)
        betas.append(float(force[col["fourbar_shank"]]))
    return DriveSplit(lo, hi, 1.0 / step, tuple(betas))


class PamKneeDrive:
    """Per physics step: the muscles' drive torque, the bumper's, and their split over two joints.

    Parameters
    ----------
    joint
        The antagonistic pair on the drive shaft.
    knee
        The four-bar linkage.
    drive_range_rad
        The drive's range (the transmission ratio is evaluated inside it: a stop yields a little).
    split
        The tabulated split (None: the whole torque on ``fourbar_drive``).
    damping_nm_s
        Explicit viscous torque ``-c theta'`` on the drive shaft (0: none).
    bumper
        ``(engage_rad, stiffness_nm_rad, damping_nm_s)`` of the knee's extension bumper (stiffness
        0: none).
    dt_s
        The physics step (the bumper looks one step ahead).
    """

    __slots__ = (
        "joint", "knee", "_lo", "_hi", "_split", "_damping", "_bumper", "_dt", "torque_nm"
    )

    def __init__(
        self,
        joint: antagonistic.SprocketJoint,
        knee: fb.FourBarParams,
        drive_range_rad: tuple[float, float],
        split: DriveSplit | None,
        damping_nm_s: float,
        bumper: tuple[float, float, float],
        dt_s: float,
    ) -> None:
        self.joint = joint
        self.knee = knee
        self._lo, self._hi = drive_range_rad
        self._split = split
        self._damping = damping_nm_s
        self._bumper = bumper
        self._dt = dt_s
        #: the drive-shaft torque of the last :meth:`forces` call, before the split (N m)
        self.torque_nm = 0.0

    def forces(
        self,
        flexor_pa: float,
        extensor_pa: float,
        theta_rad: float,
        rate_rad_s: float,
        shank_rad: float,
        shank_rate_rad_s: float,
    ) -> tuple[float, float]:
        """Return the generalised forces ``(Q_drive, Q_shank)`` (N m) for this step.

        ``theta_rad``, ``rate_rad_s``: the drive joint; ``shank_rad``, ``shank_rate_rad_s``: the
        ``fourbar_shank`` joint (knee = drive + shank).
        """
        torque = (
            antagonistic.joint_torque(flexor_pa, extensor_pa, theta_rad, rate_rad_s, self.joint)
            - self._damping * rate_rad_s
        )
        lo, hi = self._lo, self._hi
        th = lo if theta_rad < lo else (hi if theta_rad > hi else theta_rad)
        ratio = fb.knee_angle_derivative(th, self.knee)
        engage, stiffness, damping = self._bumper
        if stiffness > 0.0:
            torque += ratio * bumper_torque_nm(
                theta_rad + shank_rad,
                rate_rad_s + shank_rate_rad_s,
                engage,
                stiffness,
                damping,
                self._dt,
            )
        self.torque_nm = torque
        split = self._split
        if split is None:
            return torque, 0.0
        beta = split.beta(th)
        return torque * (1.0 + beta * (1.0 - ratio)), torque * beta


class FourBarAssembly:
    """The four-bar knee in a rig's multibody: the cut joint closed, the loop's states, the drive.

    Creates the cut joint: a ``JOINT_POINT2POINT`` constraint between the posterior bar's tip and
    the shank's posterior pivot, its frames relative to each link's centre-of-mass (inertial)
    frame, its force bounded by ``max_force_n``.

    Parameters
    ----------
    p, client_id, body
        The pybullet module, the physics client and the multibody holding the knee.
    joint_index, link_index
        The multibody's joint and link indices by URDF name.
    geometry
        The leg's geometry: the cut joint's points, the four-bar linkage, the drive's range.
    max_force_n
        The constraint's force bound.
    prefix
        The prefix of the knee's URDF names (``""``: ``fourbar_drive``, ``posterior_bar`` ...;
        ``"artificial_"``: ``artificial_fourbar_drive`` ...).
    closure_from_world_points
        How :meth:`closure_error_m` is summed: True, :func:`math.dist` of the two points' world
        positions; False, the root of the squares of each axis's sum of the two links' positions
        and rotated points. Equal to within rounding; the walking rig reports the first, the
        hanging rig the second.
    """

    def __init__(
        self,
        p,
        client_id: int,
        body: int,
        joint_index: Mapping[str, int],
        link_index: Mapping[str, int],
        geometry: LegGeometry,
        max_force_n: float,
        prefix: str = "",
        closure_from_world_points: bool = False,
    ) -> None:
        self._p = p
        self._cid = client_id
        self.body = body
        #: the four-bar linkage
        self.knee = geometry.knee
        #: the drive's range (rad)
        self.drive_range_rad = geometry.limits_rad["fourbar_drive"]
        #: joint index of each of :data:`LOOP_JOINTS`
        self.loop_joint_index = {name: joint_index[prefix + name] for name in LOOP_JOINTS}
        self._links = tuple(link_index[prefix + name] for name in CUT_LINKS)
        self._points = (geometry.closure_on_posterior_bar_m, geometry.closure_on_shank_m)
        self._from_world_points = closure_from_world_points
        post, shank = self._links
        parent = self._in_com_frame(post, self._points[0])
        child = self._in_com_frame(shank, self._points[1])
        #: the cut joint's constraint
        self.constraint_id = p.createConstraint(
            body,
            post,
            body,
            shank,
            p.JOINT_POINT2POINT,
            (0.0, 0.0, 0.0),
            parent,
            child,
            physicsClientId=client_id,
        )
        p.changeConstraint(self.constraint_id, maxForce=max_force_n, physicsClientId=client_id)

    def _in_com_frame(self, link: int, point: tuple) -> tuple:
        p = self._p
        info = p.getDynamicsInfo(self.body, link, physicsClientId=self._cid)
        inv_pos, inv_orn = p.invertTransform(info[3], info[4])
        return p.multiplyTransforms(inv_pos, inv_orn, point, (0.0, 0.0, 0.0, 1.0))[0]

    def closure_error_m(self) -> float:
        """Return the distance (m) between the cut joint's two points.

        They are the posterior bar's tip and the shank's posterior pivot D.
        """
        a, b = self._p.getLinkStates(
            self.body, self._links, computeForwardKinematics=1, physicsClientId=self._cid
        )
        post, shank = self._points
        if self._from_world_points:
            return math.dist(transform_point(a[4], a[5], post), transform_point(b[4], b[5], shank))
        pa, pb = rotate(a[5], post), rotate(b[5], shank)
        dx = a[4][0] + pa[0] - b[4][0] - pb[0]
        dy = a[4][1] + pa[1] - b[4][1] - pb[1]
        dz = a[4][2] + pa[2] - b[4][2] - pb[2]
        return math.sqrt(dx * dx + dy * dy + dz * dz)

    def check_closure(self, path: Path, command: str) -> None:
        """Refuse a URDF whose cut joint's points do not coincide with every joint at 0.

        Parameters
        ----------
        path, command
            The URDF and the command that generates it (``brhl urdf``), both named in the error.

        Raises
        ------
        ParameterError
            If the points are more than :data:`CLOSURE_TOLERANCE_M` apart (a stale file).
        """
        gap = self.closure_error_m()
        if gap > CLOSURE_TOLERANCE_M:
            raise ParameterError(
                f"URDF {path} does not match the four-bar model: the cut joint's points are "
                f"{gap * 1e3:.3f} mm "
                f"apart at full extension (regenerate it with `{command} --out {path}`)"
            )

    def loop_states(
        self, knee_rad: float, knee_rate_rad_s: float, label: str, range_name: str = ""
    ) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """Return the assembled loop's ``(angle, rate)`` at a knee angle and rate (closed form).

        Parameters
        ----------
        knee_rad, knee_rate_rad_s
            The knee (thigh-shank) angle and rate.
        label, range_name
            The error's words: ``{label} (... deg) must be in {range_name}[..., ...] deg``.

        Returns
        -------
        tuple
            ``(angle rad, rate rad/s)`` of each of :data:`LOOP_JOINTS`: the drive, the posterior
            bar, the shank.

        Raises
        ------
        ParameterError
            If the knee angle is outside the four-bar's range (the linkage cannot assemble).
        """
        kp = self.knee
        if not kp.knee_min_rad - 1e-9 <= knee_rad <= kp.knee_max_rad + 1e-9:
            raise ParameterError(
                f"{label} ({rad_to_deg(knee_rad):.3f} deg) must be in {range_name}"
                f"[{rad_to_deg(kp.knee_min_rad):.3f}, {rad_to_deg(kp.knee_max_rad):.3f}] deg"
            )
        drive = float(fb.drive_angle(float(knee_rad), kp))
        sol = fb.solve(drive, kp)
        ratio = fb.knee_angle_derivative(drive, kp)
        drive_rate = knee_rate_rad_s / ratio
        post_rate = fb.posterior_angle_derivative(drive, kp) * drive_rate
        return (
            (drive, drive_rate),
            (float(sol.fourbar_posterior), post_rate),
            (float(sol.fourbar_shank), knee_rate_rad_s - drive_rate),
        )

    def pam_drive(
        self,
        joint: antagonistic.SprocketJoint,
        independent_joint_index: Sequence[int] | None,
        damping_nm_s: float,
        bumper: tuple[float, float, float],
        dt_s: float,
    ) -> PamKneeDrive:
        """Return the muscles' drive on this knee.

        Parameters
        ----------
        joint
            The antagonistic pair on the drive shaft.
        independent_joint_index
            The degrees of freedom that move independently of the knee (:func:`drive_split`);
            None: no split (the whole torque on the drive).
        damping_nm_s, bumper, dt_s
            As :class:`PamKneeDrive`'s.
        """
        split = None
        if independent_joint_index is not None:
            split = drive_split(
                self._p,
                self._cid,
                self.body,
                self.loop_joint_index,
                independent_joint_index,
                self.drive_range_rad,
                self.knee,
            )
        return PamKneeDrive(
            joint, self.knee, self.drive_range_rad, split, damping_nm_s, bumper, dt_s
        )
