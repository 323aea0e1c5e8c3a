"""The Baxter robot's own interfaces: names, commands and state meanings (interface.py, no ROS)
and the ROS clients the core, the shelf completion and the tools drive the robot with
(client.py). The simulator offers the same interface (iropro.sim.node), so nothing above it
changes between the simulated and the real robot."""
