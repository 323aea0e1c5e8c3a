"""Waits for what the robot does run on the robot's clock (iropro.baxter.client.RobotDeadline):
a simulator slowed down by a loaded machine gets the time its motions need, and a robot clock
that stops ends the wait instead of hanging it. Both clocks are faked (no master)."""
import pytest

from iropro.baxter import client


class Clocks:
    def __init__(self):
        self.robot = 100.0
        self.wall = 5000.0


@pytest.fixture
def clocks(monkeypatch):
    c = Clocks()
    monkeypatch.setattr(client.rospy, "get_time", lambda: c.robot)
    monkeypatch.setattr(client.time, "monotonic", lambda: c.wall)
    return c


def test_a_slow_simulator_gets_the_robot_time_the_motion_needs(clocks):
    d = client.RobotDeadline(8.0, stall=20.0)
    # the simulator runs at a tenth of real time: 60 wall seconds are 6 of the robot's
    for _ in range(60):
        clocks.wall += 1.0
        clocks.robot += 0.1
        assert not d.passed()
    for _ in range(21):
        clocks.wall += 1.0
        clocks.robot += 0.1
    assert d.passed() and not d.stalled
    assert d.why() == "in 8 s of the robot's time"


def test_a_fast_simulator_ends_the_wait_on_its_own_clock(clocks):
    d = client.RobotDeadline(8.0)
    clocks.wall += 4.0
    clocks.robot += 8.0          # twice real time: 8 robot seconds in 4 wall seconds
    assert d.passed() and not d.stalled


def test_a_stopped_robot_clock_ends_the_wait_and_says_so(clocks):
    d = client.RobotDeadline(8.0, stall=20.0)
    clocks.wall += 19.0
    assert not d.passed()        # not moved for 19 s: still waiting
    clocks.wall += 2.0
    assert d.passed() and d.stalled
    assert "the robot's clock stopped for 20 s" in d.why()


def test_a_clock_that_moves_again_is_not_stalled(clocks):
    d = client.RobotDeadline(8.0, stall=20.0)
    clocks.wall += 15.0
    assert not d.passed()
    clocks.robot += 0.01
    assert not d.passed()        # it moved: the stall time starts again
    clocks.wall += 15.0
    assert not d.passed()


def test_waiting_on_the_robot_returns_when_the_condition_holds(clocks, monkeypatch):
    ticks = []

    def sleep(s):
        ticks.append(s)
        clocks.wall += s
        clocks.robot += s / 10.0     # a tenth of real time

    monkeypatch.setattr(client.time, "sleep", sleep)
    monkeypatch.setattr(client.rospy, "is_shutdown", lambda: False)
    assert client._wait_robot(lambda: clocks.robot >= 101.0, 2.0, period=0.5)
    assert not client._wait_robot(lambda: False, 2.0, period=0.5)
    assert clocks.robot >= 101.0 + 2.0
