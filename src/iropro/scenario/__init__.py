"""Scenarios: the thesis's benchmark and user-study tasks, written down as what a person does.

A scenario file (docs/SCENARIOS.md) says how the table is set, how the person teaches the robot
(a kinesthetic demonstration as gripper waypoints relative to landmarks, condition edits, type
changes, copies), which problems they pose and what must hold in the simulator afterwards.

    format     reading and checking scenario files (every mistake: file:line: field: message)
    facts      English facts over scene names, and checking them on the simulator's ground truth
    paths      a demonstration waypoint -> a gripper pose; the straight path a hand pushes along
    runner     running scenarios against a Stack (the full ROS stack, or a stand-in in tests)
    report     the report folder: markdown summary, PDDL, plans, pictures, JSON line
    ros_stack  the Stack over ROS: the core's services, the simulator's teaching interface

Nothing here but ros_stack imports rospy.
"""
