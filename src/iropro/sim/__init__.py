"""The pybullet Baxter work cell that stands in for the robot: see docs/SIMULATOR.md."""
