r"""The PyBullet engine set-up of both rigs: solver, URDF loading, name tables, free joints.

Each rig (:class:`~brhl_ros.sim.leg_sim.LegSim`, :class:`~brhl_ros.sim.biped_sim.BipedSim`) calls,
in this order and with what lies between in its own hands (the walking rig's floor, the feet's
contact dynamics):

- :func:`urdf_file`: the URDF must exist (before a physics client is opened);
- :func:`reset_engine`: an empty world with gravity along ``-z``, the fixed physics step, the
  solver's iterations (``numNonContactInnerIterations``: the four-bar's ill-conditioned loop rows),
  ``erp`` (and the contact and friction ``erp`` of a rig with contacts), no sub-steps and
  deterministic overlapping pairs (equal inputs give equal trajectories);
- :func:`load_urdf`: the multibody on a fixed base with the URDF's own inertias
  (``URDF_USE_INERTIA_FROM_FILE``, not ones guessed from the collision shapes);
- :meth:`BodyTables.read` and :meth:`BodyTables.require`: joint and link indices by URDF name;
- :func:`zero_damping`: PyBullet's default link and joint damping removed (``linearDamping =
  angularDamping = jointDamping = 0``), so the multibody is lossless but for what a rig applies;
- :func:`release_motors`: PyBullet's default velocity motors switched off (``VELOCITY_CONTROL``,
  force 0), so a joint moves only under the torques applied at each step.

:func:`rotate` and :func:`transform_point` turn points given in a link's frame into world
coordinates from the link's state (position and unit quaternion ``x, y, z, w``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Protocol, Sequence

from ..errors import ParameterError


class EngineSettings(Protocol):
    """The settings :func:`reset_engine` reads (SI units)."""

    @property
    def physics_dt_s(self) -> float:
        """Return the fixed physics step (s)."""
        ...

    @property
    def solver_iterations(self) -> int:
        """Return the constraint solver's iterations per step."""
        ...

    @property
    def inner_iterations(self) -> int:
        """Return the non-contact constraints' inner iterations per solver iteration."""
        ...

    @property
    def erp(self) -> float:
        """Return the non-contact constraints' error reduction parameter."""
        ...

    @property
    def gravity_m_s2(self) -> float:
        """Return the gravitational acceleration (m/s^2), along ``-z``."""
        ...


def urdf_file(urdf_path: str | Path, command: str) -> Path:
    """Return the URDF's path, which must name an existing file.

    Parameters
    ----------
    urdf_path
        The URDF.
    command
        The command that generates it (e.g. ``brhl urdf``), named in the error.

    Raises
    ------
    ParameterError
        If the file does not exist.
    """
    path = Path(urdf_path)
    if not path.is_file():
        raise ParameterError(
            f"URDF file ({path}) does not exist (generate it with `{command} --out {path}`)"
        )
    return path


def reset_engine(
    p,
    client_id: int,
    settings: EngineSettings,
    contact_erp: float | None = None,
    friction_erp: float | None = None,
) -> None:
    """Empty the physics client's world and set its gravity, step and solver.

    Parameters
    ----------
    p, client_id
        The pybullet module and the physics client.
    settings
        The step, the solver's iterations, ``erp`` and gravity.
    contact_erp, friction_erp
        The contacts' and the friction's error reduction parameters (``contactERP``,
        ``frictionERP``); None leaves PyBullet's.
    """
    contact = {}
    if contact_erp is not None:
        contact["contactERP"] = contact_erp
    if friction_erp is not None:
        contact["frictionERP"] = friction_erp
    p.resetSimulation(physicsClientId=client_id)
    p.setGravity(0.0, 0.0, -settings.gravity_m_s2, physicsClientId=client_id)
    p.setPhysicsEngineParameter(
        fixedTimeStep=settings.physics_dt_s,
        numSolverIterations=settings.solver_iterations,
        numNonContactInnerIterations=settings.inner_iterations,
        numSubSteps=0,
        erp=settings.erp,
        **contact,
        deterministicOverlappingPairs=1,
        physicsClientId=client_id,
    )


def load_urdf(
    p,
    client_id: int,
    path: Path,
    hint: str,
    base_position_m: tuple[float, float, float] | None = None,
) -> int:
    """Load the URDF as a fixed-base multibody with the file's inertias; return its id.

    Parameters
    ----------
    p, client_id
        The pybullet module and the physics client.
    path
        The URDF.
    hint
        What the error says to do, in its parentheses.
    base_position_m
        The base's world position; None leaves PyBullet's (the origin).

    Raises
    ------
    ParameterError
        If PyBullet cannot load the file.
    """
    placement = {} if base_position_m is None else {"basePosition": base_position_m}
    try:
        return p.loadURDF(
            str(path),
            **placement,
            useFixedBase=True,
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client_id,
        )
    except p.error:
        raise ParameterError(f"URDF {path} cannot be loaded ({hint})") from None


@dataclass(frozen=True)
class BodyTables:
    """A multibody's joint and link indices by URDF name, and its movable (non-fixed) joints."""

    joint_index: dict[str, int]
    link_index: dict[str, int]
    movable: list[int]

    @classmethod
    def read(cls, p, client_id: int, body: int) -> BodyTables:
        """Return the tables of ``body`` (``getJointInfo`` of every joint, in index order)."""
        joint_index: dict[str, int] = {}
        link_index: dict[str, int] = {}
        movable = []
        for i in range(p.getNumJoints(body, physicsClientId=client_id)):
            info = p.getJointInfo(body, i, physicsClientId=client_id)
            joint_index[info[1].decode()] = i
            link_index[info[12].decode()] = i
            if info[2] != p.JOINT_FIXED:
                movable.append(i)
        return cls(joint_index, link_index, movable)

    def require(
        self, path: Path, command: str, joints: Iterable[str], links: Iterable[str] = ()
    ) -> None:
        """Refuse a URDF that lacks one of ``joints`` or ``links``.

        Parameters
        ----------
        path
            The URDF, named in the error.
        command
            The command that generates it, named in the error.
        joints, links
            The names the rig needs, in the order the error lists the missing ones.

        Raises
        ------
        ParameterError
            If a name is missing.
        """
        missing = [n for n in joints if n not in self.joint_index] + [
            n for n in links if n not in self.link_index
        ]
        if missing:
            raise ParameterError(
                f"URDF {path} lacks {', '.join(missing)} (regenerate it with `{command}`)"
            )


def zero_damping(p, client_id: int, body: int) -> None:
    """Remove PyBullet's default damping from the base and every link of ``body``."""
    for link in range(-1, p.getNumJoints(body, physicsClientId=client_id)):
        p.changeDynamics(
            body,
            link,
            linearDamping=0.0,
            angularDamping=0.0,
            jointDamping=0.0,
            physicsClientId=client_id,
        )


def release_motors(p, client_id: int, body: int, joints: Sequence[int]) -> None:
    """Switch off PyBullet's default velocity motors of ``joints`` (indices, in this order)."""
    p.setJointMotorControlArray(
        body,
        joints,
        p.VELOCITY_CONTROL,
        forces=[0.0] * len(joints),
        physicsClientId=client_id,
    )


def transform_point(pos, orn, v) -> tuple[float, float, float]:
    """Return ``pos + R(orn) v`` (orn a unit quaternion x, y, z, w), summed left to right.

    ``R(q) v = v + 2 w (u x v) + 2 u x (u x v)``.
    """
    x, y, z, w = orn
    vx, vy, vz = v
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (
        pos[0] + vx + w * tx + y * tz - z * ty,
        pos[1] + vy + w * ty + z * tx - x * tz,
        pos[2] + vz + w * tz + x * ty - y * tx,
    )


#: Adding -0.0 leaves every float as it is (either zero's sign too): a rotation is a transform
#: from this origin to the last bit.
_NO_OFFSET = (-0.0, -0.0, -0.0)


def rotate(q: tuple, v: tuple) -> tuple[float, float, float]:
    """Rotate the vector ``v`` by the unit quaternion ``q = (x, y, z, w)``."""
    return transform_point(_NO_OFFSET, q, v)
