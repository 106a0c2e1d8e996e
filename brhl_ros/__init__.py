"""brhl_ros: simulated test-bed of a biped robot with heterogeneous legs (BRHL).

Layout
------
``brhl_ros.models``  pure physics and control laws (no rclpy, no PyBullet)
``brhl_ros.sim``     the PyBullet leg (no rclpy)
``brhl_ros.bag``     rosbag2-compatible MCAP writing and reading (no node)
``brhl_ros.nodes``   thin rclpy shells, one executable each
``brhl_ros.cli``     the ``brhl`` command: run, plot, report, bag tools
"""

__version__ = "0.1.0"
