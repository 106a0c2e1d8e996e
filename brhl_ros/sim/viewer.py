"""PyBullet's window for a person watching a rig: framed, followed, the debug panels off.

``gui: true`` (``brhl run --gui``) opens PyBullet's own window. Out of the box it shows its debug
panels (the parameter sliders and three synthetic-camera previews, a third of the window) and
looks from 5 m away, the leg a few per cent of the view. Here:

- :func:`connect` opens the window (1280 x 800) or the headless engine, and refuses a window
  without a display in one line (PyBullet would end the whole process on a failed X connection);
- :func:`frame` turns the panels and previews off and puts the camera on the rig's side (the rigs
  move in the x-z plane: the camera looks across it, yaw 0, 8 deg from above);
- :class:`WalkView` follows the walking rig's pelvis with the camera, draws the belt's marks
  (a tick every 0.25 m, so the floor visibly runs under the feet as the camera follows the
  pelvis) and shows the artificial leg's reference beside its measured angles, as text above the
  rig, updated every 0.05 s of simulated time.

Nothing here changes the physics: a run with a window steps exactly as one without.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass

from ..errors import ParameterError

#: The window's size (pixels).
WINDOW_SIZE = (1280, 800)
#: The belt's marks: spacing and length (m), and how far ahead of the pelvis they are drawn.
BELT_MARK_SPACING_M = 0.25
BELT_MARK_LENGTH_M = 0.3
BELT_MARKS_AHEAD_M = 4.0
#: Simulated time between two updates of the text (s).
TEXT_PERIOD_S = 0.05


@dataclass(frozen=True)
class CameraView:
    """Where the camera looks from: distance (m), yaw and pitch (deg), target (m, world)."""

    distance_m: float
    yaw_deg: float
    pitch_deg: float
    target_m: tuple[float, float, float]


#: The hanging leg: its whole length in view from its side.
HANGING_VIEW = CameraView(1.15, 0.0, -8.0, (0.0, 0.0, 0.55))
#: The walking rig: both legs and the pelvis from their side (the target follows the pelvis).
BIPED_VIEW = CameraView(1.9, 0.0, -8.0, (0.0, 0.0, 0.8))


def connect(p, gui: bool) -> int:
    """Return a PyBullet client: a window (``gui``) or the headless engine.

    Raises
    ------
    ParameterError
        A window asked for without a display (``DISPLAY`` unset on Linux).
    """
    if not gui:
        return p.connect(p.DIRECT)
    if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise ParameterError("gui (true) needs a display, but DISPLAY is not set")
    w, h = WINDOW_SIZE
    return p.connect(p.GUI, options=f"--width={w} --height={h}")


def frame(p, cid: int, view: CameraView) -> None:
    """Turn the window's debug panels and previews off and put the camera at ``view``."""
    for flag in (p.COV_ENABLE_GUI, p.COV_ENABLE_RGB_BUFFER_PREVIEW,
                 p.COV_ENABLE_DEPTH_BUFFER_PREVIEW, p.COV_ENABLE_SEGMENTATION_MARK_PREVIEW):
        p.configureDebugVisualizer(flag, 0, physicsClientId=cid)
    look(p, cid, view)


def look(p, cid: int, view: CameraView) -> None:
    """Put the camera at ``view``."""
    p.resetDebugVisualizerCamera(view.distance_m, view.yaw_deg, view.pitch_deg,
                                 list(view.target_m), physicsClientId=cid)


class WalkView:
    """The walking rig's window: the camera on the pelvis, the belt's marks, the reference.

    Parameters
    ----------
    p, cid
        PyBullet and the window's client.
    floor_z_m
        The belt's surface height (m): the marks lie on it.
    """

    def __init__(self, p, cid: int, floor_z_m: float = 0.0) -> None:
        self._p, self._cid = p, cid
        self._floor_z = floor_z_m + 0.001
        self._marked_to_m = -2.0
        self._text_id = -1
        self._next_text_s = 0.0
        frame(p, cid, BIPED_VIEW)

    def _mark_belt(self, pelvis_x_m: float) -> None:
        p, cid, z = self._p, self._cid, self._floor_z
        while self._marked_to_m < pelvis_x_m + BELT_MARKS_AHEAD_M:
            x = self._marked_to_m = self._marked_to_m + BELT_MARK_SPACING_M
            half = 0.5 * BELT_MARK_LENGTH_M
            p.addUserDebugLine((x, -half, z), (x, half, z), (0.15, 0.15, 0.15), 2.0,
                               physicsClientId=cid)

    def update(
        self,
        t_s: float,
        pelvis_x_m: float,
        reference_rad: tuple[float, float, float],
        actual_rad: tuple[float, float, float],
    ) -> None:
        """Follow the pelvis, extend the belt's marks and (every 0.05 s) show the reference.

        ``reference_rad`` and ``actual_rad``: the artificial hip, knee and ankle (rad).
        """
        p, cid = self._p, self._cid
        v = BIPED_VIEW
        look(p, cid, CameraView(v.distance_m, v.yaw_deg, v.pitch_deg,
                                (pelvis_x_m, 0.0, v.target_m[2])))
        self._mark_belt(pelvis_x_m)
        if t_s + 1e-9 < self._next_text_s:
            return
        self._next_text_s = t_s + TEXT_PERIOD_S
        names = ("hip", "knee", "ankle")
        text = f"t {t_s:5.2f} s  artificial leg, reference / actual [deg]:  " + "  ".join(
            f"{n} {math.degrees(r):.1f} / {math.degrees(a):.1f}"
            for n, r, a in zip(names, reference_rad, actual_rad)
        )
        self._text_id = p.addUserDebugText(
            text, (pelvis_x_m - 0.8, 0.0, 1.62), (0.05, 0.05, 0.3), 1.0,
            replaceItemUniqueId=self._text_id, physicsClientId=cid,
        )
