"""Domain objects survive the trip through iropro's ROS messages (needs the built messages)."""
from iropro import rosmsg, workcell
from iropro.domain import (ActionModel, Keyframe, Landmark, Parameter, PlanStep, Predicate,
                           Problem, WorldState)

P = Predicate


def test_landmarks_and_world_state_round_trip():
    cell = workcell.load()
    obj = Landmark("obj1", "object", "cube", (0.65, -0.3, -0.15), (0, 0, 0.3826834, 0.9238795),
                   (0.066, 0.066, 0.05), (0.8, 0.2, 0.2, 1.0), point_count=812)
    state = WorldState(cell.position_landmarks() + [obj],
                       [P("on", ("obj1", "posA")), P("clear", ("posB",))],
                       {P("on", ("obj1", "posA")): "centre 0.01 m from posA"})
    back = rosmsg.world_state_from_msg(rosmsg.world_state_to_msg(state))
    assert back == state
    assert back.reason(P("on", ("obj1", "posA"))) == "centre 0.01 m from posA"
    lm = back.landmarks["obj1"]
    assert lm.point_count == 812 and lm.type == "cube" and lm.frame == "base"
    assert all(abs(a - b) < 1e-6 for a, b in zip(lm.orientation, obj.orientation))
    assert all(abs(a - b) < 1e-6 for a, b in zip(lm.color, obj.color))


def test_action_model_with_keyframes_round_trips():
    a = ActionModel("move-grip", [Parameter("?obj", "cube"), Parameter("?to", "element")],
                    [P("clear", ("?obj",)), P("clear", ("?to",))],
                    [P("on", ("?obj", "?to")), P("clear", ("?to",), True)], "left",
                    [Keyframe("left", "pose", "?obj", (0, 0, 0.1), (1, 0, 0, 0),
                              (0.1, -0.5, 0, 1, 0, 1, 0)),
                     Keyframe("left", "gripper", gripper_command="close", gripper_position=0.0)])
    assert rosmsg.action_from_msg(rosmsg.action_to_msg(a)) == a


def test_problem_and_plan_steps_round_trip():
    p = Problem("swap", objects={"obj1": "base", "posA": "position"},
                init=[P("on", ("obj1", "posA"))], goal=[P("clear", ("posA",), True)])
    back = rosmsg.problem_from_msg(rosmsg.problem_to_msg(p))
    assert (back.objects, back.init, back.goal) == (p.objects, p.init, p.goal)
    assert back.landmarks["posA"].kind == "position" and back.landmarks["obj1"].kind == "object"
    s = PlanStep("move", ("obj1", "posA", "posB"), "move obj1 from posA to posB")
    assert rosmsg.plan_step_from_msg(rosmsg.plan_step_to_msg(s)) == s
