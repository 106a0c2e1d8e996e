"""The loop's graph as data: which nodes ``brhl run`` starts and which endpoints must match first.

A :class:`LoopGraph` names the node processes in start order, every topic's required publishers
and subscribers (the run starts only once all have matched), and the chain that names the silent
node in a stall: the first node whose newest stamp lags the plant's clock.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import topics as T
from ..rigs import Rig


@dataclass(frozen=True)
class LoopGraph:
    """The nodes and endpoints of one rig's loop.

    Attributes
    ----------
    nodes
        Node names (= executables) in start order: the recorder first, so that it subscribes
        before anything is published; the plant last.
    endpoints
        ``{topic: (publishers, subscribers)}`` by node name, all required before the first cycle.
    stall_chain
        ``((topic, node), ...)`` in loop order: in a stall, the first node whose newest stamp on
        its topic is behind the clock is the one that stopped answering (else the plant).
    """

    nodes: tuple[str, ...]
    endpoints: dict[str, tuple[tuple[str, ...], tuple[str, ...]]]
    stall_chain: tuple[tuple[str, str], ...]
    #: the rig (``plant.rig``) and the prosthesis scheme the graph runs (``passive``: none)
    rig: Rig = Rig.HANGING
    scheme: str = "passive"

    def recorded_topics(self) -> tuple[str, ...]:
        """Return every topic of the graph (what a run's bag must hold)."""
        return tuple(self.endpoints)


#: A publisher that may be any node: the user's own prosthesis controller (``--ibl external``).
ANY_NODE = "*"
#: The name the run uses for the user's own prosthesis controller in its messages.
EXTERNAL_CONTROLLER = "the external prosthesis controller"


#: The hanging rig: the source's fixed-hip experiment.
HANGING = LoopGraph(
    nodes=("recorder", "gait_reference", "pid_controller", "pam_driver", "plant"),
    endpoints={
        T.CLOCK: (("plant",), ("gait_reference", "recorder")),
        T.JOINT_STATES: (("plant",), ("pid_controller", "pam_driver", "recorder")),
        T.PAM_STATE: (("plant",), ("recorder",)),
        T.FOURBAR_CLOSURE: (("plant",), ("recorder",)),
        T.GAIT_REFERENCE: (("gait_reference",), ("pid_controller", "recorder")),
        T.JOINT_COMMANDS: (("pid_controller",), ("pam_driver", "recorder")),
        T.TRACKING_ERROR: (("pid_controller",), ("recorder",)),
        T.PAM_PRESSURES: (("pam_driver",), ("plant", "recorder")),
        T.HIP_TORQUE: (("pam_driver",), ("plant", "recorder")),
    },
    stall_chain=(
        (T.GAIT_REFERENCE, "gait_reference"),
        (T.TRACKING_ERROR, "pid_controller"),
        (T.PAM_PRESSURES, "pam_driver"),
    ),
)


def biped_graph(scheme: str = "passive") -> LoopGraph:
    """Return the walking rig's graph with the prosthesis scheme ``scheme``.

    ``passive``: the mechanical knee, no controller; ``echo``, ``impedance``, ``damper``: the
    package's ``ibl_controller`` node; ``external``: a controller the user starts themselves (any
    node publishing ``/ibl/knee_command``).
    """
    controller: tuple[str, ...] = ()
    if scheme in ("echo", "impedance", "damper"):
        controller = ("ibl_controller",)
    commanded = scheme != "passive"
    ibl_pub = controller if controller else (ANY_NODE,)
    senses = controller  # the package's controller is also required to subscribe
    endpoints = {
        T.CLOCK: (("plant",), ("gait_reference", "recorder")),
        T.JOINT_STATES: (("plant",), ("pid_controller", "pam_driver", "recorder") + senses),
        T.GAIT_REFERENCE: (("gait_reference",), ("pid_controller", "recorder")),
        T.JOINT_COMMANDS: (("pid_controller",), ("pam_driver", "recorder")),
        T.TRACKING_ERROR: (("pid_controller",), ("recorder",)),
        T.PAM_PRESSURES: (("pam_driver",), ("plant", "recorder")),
        T.HIP_TORQUE: (("pam_driver",), ("plant", "recorder")),
        T.PAM_STATE: (("plant",), ("recorder",)),
        T.FOURBAR_CLOSURE: (("plant",), ("recorder",)),
        # the controller's stance feedforward joins both feet's forces with the state
        T.ARTIFICIAL_FOOT_WRENCH: (("plant",), ("recorder", "pid_controller") + senses),
        T.BIONIC_FOOT_WRENCH: (("plant",), ("recorder", "pid_controller")),
        T.BIONIC_KNEE_STATE: (("plant",), ("recorder",) + senses),
        T.FEET_STATE: (("plant",), ("recorder",)),
        T.RIG_STATE: (("plant",), ("recorder",)),
        T.MARKERS: (("plant",), ("recorder",)),
        T.DIAGNOSTICS: (("plant", "pam_driver"), ("recorder",)),
    }
    chain = [
        (T.GAIT_REFERENCE, "gait_reference"),
        (T.TRACKING_ERROR, "pid_controller"),
        (T.PAM_PRESSURES, "pam_driver"),
    ]
    if commanded:
        endpoints[T.IBL_KNEE_COMMAND] = (ibl_pub, ("plant", "recorder"))
        chain.append((T.IBL_KNEE_COMMAND, controller[0] if controller else EXTERNAL_CONTROLLER))
    if controller:
        endpoints[T.IBL_PHASE] = (controller, ("recorder",))
        endpoints[T.IBL_SENSED] = (controller, ("recorder",))
    nodes = ("recorder", "gait_reference", "pid_controller", "pam_driver") + controller + (
        "plant",
    )
    return LoopGraph(nodes, endpoints, tuple(chain), rig=Rig.BIPED, scheme=scheme)
