"""The teaching core: from perceived landmarks to symbols, from one demonstration to an action
model, from a goal to a plan, and from a plan back to arm motions.

Every module here is plain Python (no ROS master needed) so it is unit-tested on its own;
iropro.core.node is the thin rospy shell that offers each user operation as a service.

    world          landmarks -> WorldState (types, on/clear, stacks, stable object names)
    geometry       top-centre landmark frames, relative poses, re-targeting
    demonstration  keyframes recorded during a kinesthetic demonstration
    inference      before/after states -> lifted preconditions, effects, parameters
    language       facts, actions, plans and states in plain English (and back)
    editing        checked edits of action models (conditions, parameter types)
    problems       checked edits of planning problems (initial state, goal, object types)
    hints          why there is no plan, computed from the model
    solving        one planner call -> one of five outcomes, with the plan in English
    execution      plan steps -> IK -> timed joint trajectories; the mental model
    store          SQLite persistence, one transaction per user operation
    transfer       PDDL and JSON bundle export/import
    session        TeachingCore: every user operation, as the GUI and the services see it
"""
