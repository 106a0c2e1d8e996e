"""The simulated leg: URDF generation (urdf_gen), the PyBullet simulation (leg_sim) and its physics checks (checks)."""
