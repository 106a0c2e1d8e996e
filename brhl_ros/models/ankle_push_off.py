r"""The artificial ankle's stance torque: Winter's ankle moment scaled to the rig, gated by load.

The walking rig's artificial ankle is a position servo on the walking reference (a PD at the
physics rate, :mod:`brhl_ros.sim.biped_settings`). A servo of 150 N m/rad alone cannot push off:
in late stance the forefoot carries about the weight ``W`` about 0.14-0.19 m in front of the ankle,
a plantarflexor moment of 45-60 N m, which the servo gives only 17-23 deg behind its reference.
Measured without this term: the ankle gave way, the pelvis sagged 9-13 mm below its guidance in
late single support, the guide carried 0.15-0.26 W there and the vertical force of the artificial
foot had no push-off peak. The stance term adds the moment a person's ankle makes at the same
phase, per kilogram of body mass (D. A. Winter, *Biomechanics and Motor Control of Human Gait*,
normal cadence; ``brhl_ros/data/winter_normal_gait.csv``), for the mass the legs carry:

.. math::

    \tau_{ff}(s, F_z) = -g\, m\, M_W(s)\, w(s)\, \lambda(F_z), \qquad
    \lambda = \min\left(1, \frac{F_z}{f_\lambda m g_0}\right)

with ``M_W`` Winter's ankle moment (N m/kg, + plantarflexor; the servo's torque is + dorsiflexion),
``s`` the walking reference's phase, ``m = (1 - bws) W / g_0`` the mass the legs carry, ``g`` a
gain, ``w(s)`` an onset window (a smoothstep from ``onset`` over 0.1 of the cycle: 0 before it) and
``\lambda`` a load gate: the moment is applied only as far as the foot carries load (``F_z`` the
artificial foot's measured vertical force of the last control period, ``f_\lambda`` its fraction of
the weight at which the gate is open). At toe-off the load and the moment vanish together; in
swing the term is 0.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

from ..errors import ParameterError
from ..units import G0_M_S2  # the gate's weight


@dataclass(frozen=True)
class AnklePushOffParams:
    """The stance term's parameters (module docstring).

    Attributes
    ----------
    gain
        ``g``: the share of Winter's moment per kilogram (0 switches the term off).
    gate_fraction
        ``f_lambda``: the vertical force, as a fraction of the weight the legs carry, at which the
        load gate is fully open.
    onset
        The phase from which the moment is applied (0: from heel strike).
    """

    gain: float = 1.0
    gate_fraction: float = 0.2
    onset: float = 0.0

    def __post_init__(self) -> None:
        """Refuse parameters that cannot run (ParameterError quoting the value)."""
        bounds = (("gain", 0.0, 2.0), ("gate_fraction", 1e-3, 2.0), ("onset", 0.0, 0.6))
        for name, lo, hi in bounds:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                math.isfinite(value) and lo <= value <= hi
            ):
                raise ParameterError(f"ankle push-off {name} ({value!r}) must be in [{lo}, {hi}]")


class AnklePushOff:
    """Winter's ankle moment as the artificial ankle's stance torque (module docstring).

    Parameters
    ----------
    params
        Gain, gate and onset.
    mass_kg
        The mass the legs carry (kg).
    table
        Winter's table (:func:`brhl_ros.tables.read_winter_table`; None: the shipped one).
    """

    def __init__(self, params: AnklePushOffParams, mass_kg: float, table=None) -> None:
        from ..tables import read_winter_table

        if not (math.isfinite(mass_kg) and mass_kg > 0.0):
            raise ParameterError(f"ankle push-off mass_kg ({mass_kg!r}) must be > 0")
        self.params = params
        self.mass_kg = float(mass_kg)
        t = read_winter_table() if table is None else table
        self._phase = [p / 100.0 for p in t.numbers("pct")]
        self._moment = list(t.numbers("ankle_Nm_per_kg"))
        self._gate_n = params.gate_fraction * self.mass_kg * G0_M_S2

    def moment_nm_per_kg(self, phase: float) -> float:
        """Return Winter's ankle moment at ``phase`` (N m/kg, + plantarflexor; interpolated)."""
        s = phase % 1.0
        xs, ys = self._phase, self._moment
        i = bisect.bisect_right(xs, s) - 1
        if i >= len(xs) - 1:  # past the last row: towards the first, one cycle later
            x1, y1 = 1.0 + xs[0], ys[0]
        else:
            x1, y1 = xs[i + 1], ys[i + 1]
        return ys[i] + (s - xs[i]) / (x1 - xs[i]) * (y1 - ys[i])

    def torque_nm(self, phase: float, vertical_force_n: float) -> float:
        """Return the stance torque (N m, + dorsiflexion) at ``phase`` under the foot's load."""
        p = self.params
        if p.gain == 0.0 or vertical_force_n <= 0.0:
            return 0.0
        s = phase % 1.0
        window = 1.0
        if p.onset > 0.0 and s < 0.8:
            u = min(max((s - p.onset) / 0.1, 0.0), 1.0)
            window = u * u * (3.0 - 2.0 * u)
        gate = min(1.0, vertical_force_n / self._gate_n)
        return -p.gain * self.mass_kg * self.moment_nm_per_kg(s) * window * gate
