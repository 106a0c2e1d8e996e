# The source's setting: ideal valves (pressure = set point, no dynamics) and the PID alone.
# Laid over config/brhl.yaml by `brhl run --config config/ideal_valves_pid.yaml`.
# Measured: docs/control.md (knee 0.42 deg RMS / 1.32 deg max over 10 cycles at 105 steps/min).

pid_controller:
  ros__parameters:
    feedforward: false
    knee.kp: 2500.0  # N m/rad
    knee.ti_s: 0.3  # s
    knee.td_s: 0.01  # s
    knee.n_filter: 40.0
    knee.ff_advance_s: 0.0  # s

pam_driver:
  ros__parameters:
    valves: ideal
