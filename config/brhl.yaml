# The default experiment: parameters of every node of the loop, as ROS 2 parameter files have them
# (load one node's part with `--ros-args --params-file config/brhl.yaml`).
# `brhl run` reads this file, refuses unknown keys and out-of-range values, and starts each node with it.

plant:
  ros__parameters: {}

gait_reference:
  ros__parameters: {}

pid_controller:
  ros__parameters: {}

pam_driver:
  ros__parameters: {}

recorder:
  ros__parameters: {}
