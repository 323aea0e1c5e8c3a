"""Execution: re-targeted keyframes, IK within limits, timed trajectories, the mental model,
and the perception check that stops at a mismatch."""

import numpy as np
import pytest
from core_helpers import (CELL, PAD_TOP, GantryKinematics, RecordingArms, RecordingGripper, at)
from test_core_problems import domain_with, solver, swap_scene, taught_move
from test_core_teaching import demonstrate_move

from iropro.core import geometry
from iropro.core.editing import ActionEditor
from iropro.core.execution import MentalModel, PlanExecutor, min_jerk_trajectory
from iropro.core.world import ObjectTracker, WorldStateBuilder
from iropro.domain import PlanStep, Predicate

P = Predicate
VOCAB = CELL.vocabulary()
SPEED = CELL.speed_fraction


def executor(domain, arms=None, kin=None, perceive=None):
    kin = kin or GantryKinematics()
    ex = PlanExecutor(domain, VOCAB, {"left": kin, "right": kin}, arms or RecordingArms(),
                      RecordingGripper(), SPEED, perceive)
    return ex


def swap_plan():
    prob, state = swap_scene()
    prob.goal = [P("on", ("obj1", "posB")), P("on", ("obj2", "posA"))]
    dom = domain_with(taught_move())
    return dom, prob, solver().solve(dom, prob)


def test_min_jerk_trajectories_respect_the_speed_limit_and_start_and_end_at_rest():
    vmax = [1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0]
    pts = min_jerk_trajectory([0] * 7, [0.9, -0.3, 0, 0, 2.0, 0, 0], vmax, 0.7, samples=200,
                              min_spacing=0)
    peak = np.max(np.abs([p.velocities for p in pts]) / np.array(vmax))
    assert peak == pytest.approx(0.7, rel=1e-3)           # exactly the allowed fraction
    assert pts[-1].positions == pytest.approx([0.9, -0.3, 0, 0, 2.0, 0, 0])
    assert pts[-1].velocities == pytest.approx([0] * 7, abs=1e-12)
    assert pts[-1].time == pytest.approx(1.875 * 0.9 / (0.7 * 1.5))
    assert all(b.time > a.time for a, b in zip(pts, pts[1:]))
    assert min_jerk_trajectory([0] * 7, [0] * 7, vmax, 0.7)[-1].time == 0.5   # minimum duration
    # by default points are at least 0.1 s apart (here 1.6 s: 16 points, not 20)
    spaced = min_jerk_trajectory([0] * 7, [0.9, -0.3, 0, 0, 2.0, 0, 0], vmax, 0.7)
    assert len(spaced) == 16 and spaced[0].time >= 0.1
    with pytest.raises(ValueError, match="same number of joints"):
        min_jerk_trajectory([0] * 7, [0] * 6, vmax, 0.7)


def test_the_swap_plan_runs_and_the_mental_model_ends_in_the_goal():
    dom, prob, sol = swap_plan()
    arms, kin = RecordingArms(), GantryKinematics()
    ex = executor(dom, arms, kin)
    progress = []
    ex.feedback = progress.append
    result = ex.execute(sol.steps, MentalModel(prob.initial_state()))
    assert result.success and result.steps_done == 3 and result.message == "done: 3 steps"
    model = result.model
    assert prob.goal_holds(model)
    # landmark poses: each base now stands on the other pad
    for obj, pad in (("obj1", "posB"), ("obj2", "posA")):
        lm, p = model.landmarks[obj], model.landmarks[pad]
        assert geometry.xy_distance(lm.position, p.position) < 1e-6
        assert lm.position[2] == pytest.approx(PAD_TOP + 0.02)
    # every pose keyframe was reached exactly (FK of the trajectory's end = the target)
    n_pose = sum(1 for k in dom.action("move").keyframes if k.kind == "pose")
    # each step: its poses, then back to where the arm started (out of the camera's view)
    assert len(arms.trajectories) == 3 * (n_pose + 1)
    home = arms.trajectories[n_pose][2][-1].positions
    assert home == pytest.approx([0.66, -0.7, 0.18, 0, 0, 0, 0])
    for arm, names, pts in arms.trajectories:
        assert arm == "right" and names == kin.joint_names
        speeds = np.abs([p.velocities for p in pts]) / np.array(kin.max_velocity)
        assert np.max(speeds) <= SPEED + 1e-9
    grips = ex.gripper.commands
    assert [c for _, c, _ in grips] == ["close", "open"] * 3
    # IK was seeded with the joints saved at demonstration time first
    assert kin.calls[0][2] == tuple(0.1 * i for i in range(7))
    assert progress[0].text == f"step 1/3 ({sol.steps[0].text}) - keyframe 1/8"
    assert (progress[-1].step, progress[-1].keyframe, progress[-1].keyframes_total) == (2, 7, 8)


def test_the_place_demonstrated_on_a_pad_stacks_onto_an_object_once_generalised():
    move = ActionEditor(VOCAB).set_type(taught_move(), "to", "element").action
    dom = domain_with(move)
    b = WorldStateBuilder(CELL, ObjectTracker())
    state = b.build([at("posA", "cube"), at("posC", "base")]).state
    arms, kin = RecordingArms(), GantryKinematics()
    ex = executor(dom, arms, kin)
    result = ex.execute([PlanStep("move", ("obj1", "posA", "obj2"))], MentalModel(state))
    assert result.success
    cube, base = result.model.landmarks["obj1"], result.model.landmarks["obj2"]
    assert geometry.xy_distance(cube.position, base.position) < 1e-6
    assert cube.position[2] == pytest.approx(PAD_TOP + 0.04 + 0.025)
    assert result.model.holds(P("on", ("obj1", "obj2")))
    # the place pose is as high above the base's top as the demo's was above posC's pad
    place = [t for t in arms.trajectories][4][2][-1].positions
    assert place[2] == pytest.approx(PAD_TOP + 0.04 + 0.04)


def test_a_target_out_of_reach_stops_the_step_before_the_arm_moves():
    dom, prob, sol = swap_plan()
    arms = RecordingArms()
    low_ceiling = GantryKinematics(upper=(1.0, 0.9, -0.1, 3, 1, 1, 1))
    result = executor(dom, arms, low_ceiling).execute(sol.steps, MentalModel(prob.initial_state()))
    assert not result.success and result.steps_done == 0
    assert "step 1/3" in result.message and "keyframe 1: no arm configuration reaches" in \
        result.message and "outside" in result.message
    assert arms.trajectories == []


def test_an_arm_failure_and_a_cancel_stop_execution_with_a_message():
    dom, prob, sol = swap_plan()
    result = executor(dom, RecordingArms(fail_at=2)).execute(
        sol.steps, MentalModel(prob.initial_state()))
    assert not result.success and "path tolerance violated on j2" in result.message
    arms = RecordingArms(stop_after=3)
    flag = [False]
    arms.stop_flag = flag
    ex = executor(dom, arms)
    ex.should_stop = lambda: flag[0]
    result = ex.execute(sol.steps, MentalModel(prob.initial_state()))
    assert result.cancelled and not result.success and len(arms.trajectories) == 3
    assert result.message.startswith("cancelled during step 1/3")


def test_a_step_whose_preconditions_the_model_denies_does_not_start():
    dom, prob, sol = swap_plan()
    arms = RecordingArms()
    result = executor(dom, arms).execute(sol.steps[1:], MentalModel(prob.initial_state()))
    second = sol.steps[1]
    assert not result.success and f"the robot's model says '{second.args[2]} is clear' does " \
                                  f"not hold" in result.message
    assert arms.trajectories == []


def scripted_camera(scenes):
    """What the camera sees after each step: a list of box lists, one per call."""
    builder = WorldStateBuilder(CELL, ObjectTracker())
    # the tracker starts from the detection the problem was made from
    builder.build([at("posA", "base"), at("posB", "base")])
    calls = []

    def perceive(model_objects):
        builder.tracker.follow(model_objects)
        calls.append(len(calls))
        return builder.build(scenes[len(calls) - 1]).state
    return perceive, calls


def test_perception_agrees_before_and_after_every_step():
    dom, prob, sol = swap_plan()
    # reconstruct where things are after each step of this plan, as boxes on pads
    where = {"obj1": "posA", "obj2": "posB"}
    scenes = [[at("posA", "base"), at("posB", "base")]]
    for s in sol.steps:
        where[s.args[0]] = s.args[2]
        scenes.append([at(where[o], "base", dx=0.004) for o in ("obj1", "obj2")])
    perceive, calls = scripted_camera(scenes)
    result = executor(dom, perceive=perceive).execute(
        sol.steps, MentalModel(prob.initial_state()), True)
    assert result.success and len(calls) == 4
    # the model adopted the perceived poses
    assert result.model.landmarks["obj1"].position[0] == pytest.approx(
        CELL.positions["posB"][0] + 0.004)


def test_a_mismatch_stops_execution_naming_the_fact():
    dom, prob, sol = swap_plan()
    first = sol.steps[0]
    moved, src, dst = first.args
    other = "obj1" if moved == "obj2" else "obj2"
    # the object slipped: after step 1 it is still where it was
    start = {"obj1": "posA", "obj2": "posB"}
    seen = [at(start["obj1"], "base"), at(start["obj2"], "base")]
    perceive, _ = scripted_camera([seen, seen])
    result = executor(dom, perceive=perceive).execute(
        sol.steps, MentalModel(prob.initial_state()), True)
    assert not result.success and result.steps_done == 1
    assert f"the robot expected '{moved} is on {dst}' but perception does not see it" in \
        result.message
    assert f"perception sees '{moved} is on {src}', which the robot did not expect" in \
        result.message
    assert P("on", (moved, dst)) in result.mismatches
    assert P("on", (moved, src), True) in result.mismatches
    assert result.perceived.holds(P("on", (moved, src)))
    assert "plan again" in result.message
    assert other  # the other object was never touched


def test_replay_follows_the_objects_current_place():
    demo, _ = demonstrate_move()                      # shown on obj1 at posA -> posC
    b = WorldStateBuilder(CELL, ObjectTracker())
    b.build([at("posA", "base")])
    now = b.build([at("posA", "base", dx=0.03, dy=-0.02)]).state      # someone nudged it
    arms, kin = RecordingArms(), GantryKinematics()
    result = executor(domain_with(), arms, kin).replay(demo.keyframes, MentalModel(now), "move")
    assert result.success and result.message == "replayed move: 8 keyframes"
    grasp = arms.trajectories[1][2][-1].positions
    assert grasp[0] == pytest.approx(CELL.positions["posA"][0] + 0.03)
    assert grasp[1] == pytest.approx(CELL.positions["posA"][1] - 0.02)
    obj = result.model.landmarks["obj1"]
    assert geometry.xy_distance(obj.position, now.landmarks["posC"].position) < 1e-6


def test_a_scene_that_changed_since_detection_stops_before_the_arm_moves():
    dom, prob, sol = swap_plan()
    perceive, _ = scripted_camera([[at("posA", "base"), at("posC", "base")]])  # obj2 moved
    arms = RecordingArms()
    result = executor(dom, arms, perceive=perceive).execute(
        sol.steps, MentalModel(prob.initial_state()), True)
    assert not result.success and result.steps_done == 0 and arms.trajectories == []
    assert result.message.startswith("before step 1: ")
    assert "the robot expected 'obj2 is on posB' but perception does not see it" in result.message
    assert "The scene is not as the problem says" in result.message


def test_at_the_edge_of_reach_a_few_millimetres_are_accepted_and_said():
    dom, prob, sol = swap_plan()
    grasp_z = PAD_TOP + 0.04            # the demo's grasp height on a base
    # the arm cannot get lower than 4 mm above the grasp: strict IK fails, 4 mm is accepted
    kin = GantryKinematics(lower=(0.3, -0.9, grasp_z + 0.004, -3.0, -1, -1, -1))
    result = executor(dom, RecordingArms(), kin).execute(
        sol.steps, MentalModel(prob.initial_state()))
    assert result.success
    assert "keyframe 2 reached 4 mm and 0.0 deg from its target (edge of the arm's reach)" in \
        result.message and result.message.startswith("done: 3 steps; step 1/3")
    # 2 cm is too far (position_tolerance 1 cm): refused before the arm moves
    kin = GantryKinematics(lower=(0.3, -0.9, grasp_z + 0.02, -3.0, -1, -1, -1))
    arms = RecordingArms()
    result = executor(dom, arms, kin).execute(sol.steps, MentalModel(prob.initial_state()))
    assert not result.success and arms.trajectories == []


def test_the_swap_on_baxters_own_kinematics():
    """The same plan with iropro.kinematics (the simulator's arm model): every keyframe is
    solved within the joint limits before the arm moves, and the trajectories end there."""
    from iropro.kinematics import ArmKinematics
    dom, prob, sol = swap_plan()
    kin = {a: ArmKinematics(a) for a in ("left", "right")}
    right = kin["right"]
    start = right.ik(CELL.arms["right"].start_position, (0.0, 1.0, 0.0, 0.0))
    arms = RecordingArms(start=list(start))
    ex = PlanExecutor(dom, VOCAB, kin, arms, RecordingGripper(), SPEED)
    result = ex.execute(sol.steps, MentalModel(prob.initial_state()))
    assert result.success, result.message
    assert prob.goal_holds(result.model)
    lower, upper = np.array(right.lower), np.array(right.upper)
    for arm, names, pts in arms.trajectories:
        assert names == list(right.joint_names)
        end = np.array(pts[-1].positions)
        assert np.all(end >= lower - 1e-9) and np.all(end <= upper + 1e-9)
        speeds = np.abs([p.velocities for p in pts]) / np.array(right.max_velocity)
        assert np.max(speeds) <= SPEED + 1e-9
    # the grasp of step 1 is on the moved base's top centre
    moved = sol.steps[0].args[0]
    top = prob.landmarks[moved].position[2] + prob.landmarks[moved].size[2] / 2.0
    grasp = right.fk(arms.trajectories[1][2][-1].positions)[0]
    assert abs(grasp[2] - top) < 0.01
    assert geometry.xy_distance(grasp, prob.landmarks[moved].position) < 0.01


def test_what_stands_on_a_carried_object_rides_along_in_the_model():
    """A side grasp carries a pile: the roof on the cube goes where the cube goes, and settles
    by as much as the cube does (the demo's house rebuilt elsewhere carries cube and roof)."""
    from iropro.domain import KIND_OBJECT, Landmark, WorldState
    cube = CELL.object_types["cube"].size
    roof = CELL.object_types["roof"].size
    mx, my = CELL.positions["posM"]
    cx, cy = CELL.positions["posC"]
    k_z = PAD_TOP + cube[2] / 2.0
    r_z = PAD_TOP + cube[2] + roof[2] / 2.0
    state = WorldState([Landmark("k1", KIND_OBJECT, "cube", (mx, my, k_z), (0, 0, 0, 1), cube),
                        Landmark("r1", KIND_OBJECT, "roof", (mx, my, r_z), (0, 0, 0, 1), roof)]
                       + list(CELL.position_landmarks()),
                       [P("on", ("k1", "posM")), P("on", ("r1", "k1"))])
    model = MentalModel(state)
    grip = ((mx, my + 0.01, k_z), (0.0, 0.0, 0.0, 1.0))
    assert model.grasp("left", grip) == "k1"
    lifted = ((cx, cy + 0.01, k_z + 0.05), (0.0, 0.0, 0.0, 1.0))
    model.carry("left", lifted)
    assert model.state.landmarks["r1"].position == pytest.approx((cx, cy, r_z + 0.05))
    assert model.release("left", lifted) == "k1"
    assert model.state.landmarks["k1"].position == pytest.approx((cx, cy, k_z))
    assert model.state.landmarks["r1"].position == pytest.approx((cx, cy, r_z))


def test_what_is_set_down_on_a_position_rests_as_far_below_its_top_as_perceived_ones_stood():
    """The simulator's positions are tape on the table: a cube perceived on posM stands on the
    table, 5 mm below the cell's nominal pad top. Set down on posC, the model must put it there
    too (a suction cup taught on perceived boxes seals only within 3 mm), and a roof that
    started on the cube, set down on a position, stands as the others did (their median)."""
    from iropro.domain import KIND_OBJECT, Landmark, WorldState
    cube = CELL.object_types["cube"].size
    roof = CELL.object_types["roof"].size
    table = CELL.table.height
    mx, my = CELL.positions["posM"]
    cx, cy = CELL.positions["posC"]
    bx, by = CELL.positions["posB"]
    k_z = table + cube[2] / 2.0
    r_z = table + cube[2] + roof[2] / 2.0
    state = WorldState([Landmark("k1", KIND_OBJECT, "cube", (mx, my, k_z), (0, 0, 0, 1), cube),
                        Landmark("r1", KIND_OBJECT, "roof", (mx, my, r_z), (0, 0, 0, 1), roof)]
                       + list(CELL.position_landmarks()),
                       [P("on", ("k1", "posM")), P("on", ("r1", "k1"))])
    model = MentalModel(state)
    assert model.floors == {"k1": pytest.approx(table - PAD_TOP)}
    grip = ((mx, my, r_z), (0.0, 0.0, 0.0, 1.0))
    assert model.grasp("right", grip) == "r1"
    model.carry("right", ((bx, by, r_z + 0.03), (0.0, 0.0, 0.0, 1.0)))
    assert model.release("right", ((bx, by, r_z + 0.03), (0, 0, 0, 1)), "posB") == "r1"
    assert model.state.landmarks["r1"].position[2] == pytest.approx(table + roof[2] / 2.0)
    copy = model.copy()
    assert copy.grasp("left", ((mx, my, k_z), (0.0, 0.0, 0.0, 1.0))) == "k1"
    assert copy.release("left", ((cx, cy, k_z + 0.01), (0, 0, 0, 1)), "posC") == "k1"
    assert copy.state.landmarks["k1"].position == pytest.approx((cx, cy, k_z))
    # a position higher than the others (a step on the table): as far below its own top
    raised = copy.copy()
    raised.state.landmarks["posB"].position = tuple(
        np.add(raised.state.landmarks["posB"].position, (0.0, 0.0, 0.04)))
    assert raised.grasp("left", ((cx, cy, k_z), (0.0, 0.0, 0.0, 1.0))) == "k1"
    assert raised.release("left", ((bx, by, k_z + 0.06), (0, 0, 0, 1)), "posB") == "k1"
    assert raised.state.landmarks["k1"].position[2] == pytest.approx(k_z + 0.04)
    # nothing perceived on a position yet: on the position's own top
    alone = WorldState([Landmark("r1", KIND_OBJECT, "roof", (mx, my, 0.1), (0, 0, 0, 1), roof)]
                       + list(CELL.position_landmarks()), [])
    m = MentalModel(alone)
    assert m.floors == {}
    assert m.grasp("right", ((mx, my, 0.1), (0, 0, 0, 1))) == "r1"
    m.release("right", ((cx, cy, 0.1), (0, 0, 0, 1)), "posC")
    assert m.state.landmarks["r1"].position[2] == pytest.approx(PAD_TOP + roof[2] / 2.0)


def test_a_matching_check_updates_how_an_object_stands_on_its_position():
    """After a check that agrees, the perceived bottom of an object on a position is what the
    model sets it down by next time (the model keeps no stale floor from the first detection)."""
    from iropro.domain import KIND_OBJECT, Landmark, WorldState
    cube = CELL.object_types["cube"].size
    mx, my = CELL.positions["posM"]
    z = PAD_TOP + cube[2] / 2.0
    state = WorldState([Landmark("k1", KIND_OBJECT, "cube", (mx, my, z), (0, 0, 0, 1), cube)]
                       + list(CELL.position_landmarks()), [P("on", ("k1", "posM"))])
    model = MentalModel(state)
    assert model.floors["k1"] == pytest.approx(0.0)
    seen = state.copy()
    seen.landmarks["k1"].position = (mx, my, z - 0.004)
    PlanExecutor._adopt_poses(model, seen)
    assert model.state.landmarks["k1"].position[2] == pytest.approx(z - 0.004)
    assert model.floors["k1"] == pytest.approx(-0.004)
