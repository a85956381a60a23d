"""Studies over many offline runs of a scenario (no ROS): the critical clearing time (cct)."""
