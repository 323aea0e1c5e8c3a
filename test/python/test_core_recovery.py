"""Recovery while executing: a step that fails (the object is not where the robot thought, so
the gripper closes on nothing; perception disagrees with the model) is followed by what the
execution was told: plan again from what is seen, wait for the person's choice (retry,
continue, replan, stop), or stop. On the small simulated table of the session tests."""
import threading
import time

import pytest
from core_helpers import (CELL, SPEED_FRACTION, GantryKinematics, TableWorld, TableWorldArms,
                          breadth_first_planner)
from test_core_session import teach_move

from iropro.core.errors import CoreError
from iropro.core.execution import MotionError, PlanExecutor
from iropro.core.session import TeachingCore
from iropro.core.store import Store


class MeddlingArms(TableWorldArms):
    """Arms on the table world; after trajectory number `at` a person moves a box."""

    def __init__(self, world, kin, meddle):
        super().__init__(world, kin)
        self.meddle = meddle
        self.restarted = ""       # the robot's driver, once it restarted (as RosArms says)

    def follow(self, arm, joint_names, points, should_stop):
        if self.restarted:
            raise MotionError(f"the robot's driver ({self.restarted}) went away during the "
                              f"plan's execution")
        super().follow(arm, joint_names, points, should_stop)
        self.meddle(self.trajectories)

    def watch_robot(self, on):
        self.restarted = ""       # the driver as it is now is the one watched

    def robot_restarted(self):
        return self.restarted


@pytest.fixture
def cell(tmp_path):
    world = TableWorld([("base", "posA")])
    kin = GantryKinematics()
    hooks = {"meddle": lambda n: None}

    def factory(domain):
        arms = MeddlingArms(world, kin, lambda n: hooks["meddle"](n))
        hooks["arms"] = arms
        return PlanExecutor(domain, CELL.vocabulary(), {"left": kin, "right": kin}, arms,
                            world, SPEED_FRACTION)
    core = TeachingCore(CELL, Store(str(tmp_path / "iropro.db")), world,
                        breadth_first_planner(), factory)
    teach_move(core, world)
    core.generate_action("move")
    core.edit_condition("move", "precondition", "obj is clear")
    world.boxes["b0"][1:3] = CELL.positions["posA"]          # back where it was shown
    core.add_problem("p")
    det = core.detect_initial_state("p")
    obj = next(f.args[0] for f in det.problem.init if f.name == "on")
    core.edit_goal("p", f"{obj} is on posB")
    assert len(core.solve("p").solution.steps) == 1
    return core, world, hooks


def put(world, box, position):
    world.boxes[box][1:3] = CELL.positions[position]


def meddle_once(hooks, world, at, position):
    """After the `at`-th trajectory the person moves the base to another position."""
    def meddle(n):
        if n == at:
            put(world, "b0", position)
    hooks["meddle"] = meddle


def test_an_object_moved_before_the_plan_runs_is_seen_and_the_plan_made_again(cell):
    core, world, _ = cell
    put(world, "b0", "posM")                          # moved after solving, before executing
    result = core.execute("p", check_perception=True)
    assert result.success, result.message
    assert world.where()["b0"][1] == "posB"
    assert result.replans == 1 and len(result.recoveries) == 1
    assert "before step 1" in result.recoveries[0]
    assert "detected the scene and planned again from what is there: 1 step" in \
        result.recoveries[0]
    # the problem starts from what was seen now
    p = core.open_problem("p").problem
    assert any(f.name == "on" and f.args[1] == "posM" for f in p.init)


def test_an_empty_grip_fails_the_step_and_execution_plans_again(cell):
    core, world, hooks = cell
    meddle_once(hooks, world, 1, "posC")      # while the arm approaches, the base is moved
    feedback = []
    result = core.execute("p", check_perception=False, feedback=feedback.append)
    assert result.success, result.message
    assert world.where()["b0"][1] == "posB"
    assert "closed on nothing" in result.recoveries[0]
    assert [f.state for f in feedback].count("recovering") == 1
    assert result.steps_done == 1 and result.replans == 1


def test_stop_ends_at_the_failed_step(cell):
    core, world, hooks = cell
    meddle_once(hooks, world, 1, "posC")
    result = core.execute("p", check_perception=False, on_failure="stop")
    assert not result.success and "closed on nothing" in result.message
    assert result.recoveries == [] and result.replans == 0
    assert world.where()["b0"][1] == "posC"


def test_replanning_stops_at_its_limit(cell):
    core, world, hooks = cell
    spots = iter(["posC", "posM"] * 10)
    close = world.command

    def snatch(arm, command, position):     # whenever the gripper closes, the base is gone
        if command == "close":
            put(world, "b0", next(spots))
        close(arm, command, position)
    world.command = snatch
    result = core.execute("p", check_perception=False, max_replans=2)
    assert not result.success and result.replans == 2
    assert "gave up after 2 re-plans" in result.message
    assert "not planned again" in result.recoveries[-1]


def restart_once(hooks, at):
    """After the `at`-th trajectory the robot's driver restarts (a simulator respawned)."""
    def meddle(n):
        if n == at:
            hooks["arms"].restarted = "/sim"
    hooks["meddle"] = meddle


def test_a_robot_restarted_mid_plan_is_not_recovered_from_by_itself(cell):
    # what the grippers hold and what the arm did of its last command are not known after a
    # restart: the core does not plan again and move by itself; the message says why
    core, world, hooks = cell
    restart_once(hooks, 1)
    result = core.execute("p", check_perception=False)
    assert not result.success
    assert "the robot's driver (/sim) went away" in result.message
    assert result.replans == 0 and len(result.recoveries) == 1
    assert "not recovered by itself: the robot's driver (/sim) restarted" in \
        result.recoveries[0]
    assert world.where()["b0"][1] == "posA"


def answer(core, feedback, choice, before=None, timeout=10.0):
    """The person: waits until the execution asks, then answers."""
    def person():
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if feedback and feedback[-1].state == "waiting_for_choice":
                if before:
                    before()
                core.choose(choice)
                return
            time.sleep(0.01)
    t = threading.Thread(target=person, daemon=True)
    t.start()
    return t


def test_ask_waits_and_retry_runs_the_step_again_once_the_person_put_things_right(cell):
    core, world, hooks = cell
    meddle_once(hooks, world, 1, "posC")
    feedback = []
    person = answer(core, feedback, "retry", before=lambda: put(world, "b0", "posA"))
    result = core.execute("p", check_perception=False, feedback=feedback.append,
                          on_failure="ask")
    person.join()
    assert result.success, result.message
    waiting = [f for f in feedback if f.state == "waiting_for_choice"][0]
    assert waiting.choices == ["retry", "continue", "replan", "stop"]
    assert "closed on nothing" in waiting.failure
    assert "tried again, as chosen" in result.recoveries[0]
    assert world.where()["b0"][1] == "posB"


def test_after_a_restart_the_person_may_retry_with_the_robot_as_it_is_now(cell):
    core, world, hooks = cell
    restart_once(hooks, 1)
    feedback = []
    person = answer(core, feedback, "retry")
    result = core.execute("p", check_perception=False, feedback=feedback.append,
                          on_failure="ask")
    person.join()
    assert result.success, result.message
    waiting = [f for f in feedback if f.state == "waiting_for_choice"][0]
    assert "(/sim) went away" in waiting.failure
    assert "tried again, as chosen" in result.recoveries[0]
    assert world.where()["b0"][1] == "posB"


def test_continue_takes_the_step_as_done_by_the_person(cell):
    core, world, hooks = cell
    meddle_once(hooks, world, 1, "posC")
    feedback = []
    person = answer(core, feedback, "continue", before=lambda: put(world, "b0", "posB"))
    result = core.execute("p", check_perception=False, feedback=feedback.append,
                          on_failure="ask")
    person.join()
    assert result.success, result.message
    assert "taken as done, as chosen" in result.recoveries[0]
    assert world.where()["b0"][1] == "posB"


def test_choices_are_refused_when_nothing_waits_or_unknown(cell):
    core, world, hooks = cell
    with pytest.raises(CoreError, match="no execution is waiting"):
        core.choose("retry")
    meddle_once(hooks, world, 1, "posC")
    feedback = []
    box = {}

    def person():
        while not feedback or feedback[-1].state != "waiting_for_choice":
            time.sleep(0.01)
        try:
            core.choose("panic")
        except CoreError as exc:
            box["refused"] = str(exc)
        core.choose("stop")
    t = threading.Thread(target=person, daemon=True)
    t.start()
    result = core.execute("p", check_perception=False, feedback=feedback.append,
                          on_failure="ask")
    t.join(10)
    assert "choose one of retry, continue, replan, stop" in box["refused"]
    assert not result.success and result.recoveries == [
        f"{result.message}: stopped, as chosen"]
    with pytest.raises(CoreError, match="on_failure must be replan, ask or stop"):
        core.execute("p", on_failure="pray")
