"""Units: the one conversion between radians (inside) and degrees (where a person reads), and g.

Both functions take a float or a numpy array and return the same kind. They multiply by the same
constants as :func:`math.degrees` and :func:`math.radians`, so a float gives bit-identical results.
:data:`G0_M_S2` is the one gravity every weight, the simulations and Winter's forces per kilogram
use.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, TypeVar

if TYPE_CHECKING:
    import numpy as np

#: Degrees in one radian, ``180 / pi``.
DEG_PER_RAD = 180.0 / math.pi
#: Radians in one degree, ``pi / 180``.
RAD_PER_DEG = math.pi / 180.0

#: Standard gravity as the package rounds it (m/s^2): the simulations' gravity, every weight
#: ``m g``, and Winter's forces per kilogram in body weights.
G0_M_S2 = 9.81

#: A float or a numpy array of angles.
Angle = TypeVar("Angle", float, "np.ndarray")


def rad_to_deg(angle_rad: Angle) -> Angle:
    """Return ``angle_rad`` in degrees, ``deg = rad * 180 / pi``."""
    return angle_rad * DEG_PER_RAD


def deg_to_rad(angle_deg: Angle) -> Angle:
    """Return ``angle_deg`` in radians, ``rad = deg * pi / 180``."""
    return angle_deg * RAD_PER_DEG
