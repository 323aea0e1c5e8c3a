"""Driving a Baxter (or the simulator, which offers the same interface) over ROS.

BaxterRobot holds what every user of the robot needs: its state and enabling, the joint
states, and per side a Limb (trajectories, zero-gravity teaching, holding) and a Gripper
(open, close, calibrate, with the wait until it has settled). Names come from
iropro.baxter.interface, relative to the robot's namespace, so a stack under a namespace finds
its own robot.

Waits for what the robot does (a trajectory to its end, a gripper to settle, the arm to come to
rest) are on the robot's clock, ROS time: in simulation the simulator's /clock, on the real robot
the wall clock. A trajectory of 8 s takes 8 s of the robot's time however slowly a loaded
machine runs the simulator; with a wall-clock deadline (its length + 10 s), at a load average of
27 core_sim reported a correct motion as "did not finish its motion in time". A robot clock
that stops moving for STALLED_CLOCK wall seconds ends such a wait too, so a simulator that died
never hangs its caller. Waits for connections and echoes, and the zero-g stream, are on the wall
clock: the stream is paced by it and the robot's command timeout is set (~zero_g_timeout) well
above its period, so a busy machine does not drop the arm out of teaching mode.

A wait on another node also ends when that node dies (iropro.liveness): the trajectory wait
when the arm's trajectory server goes away, the gripper's when the robot's driver (the
publisher of joint states) does, each saying what went away, within 0.5 s.
"""
from __future__ import annotations

import threading
import time
from typing import Callable, Dict, List, Optional

import actionlib
import rospy
from baxter_core_msgs.msg import (AssemblyState, EndEffectorCommand, EndEffectorProperties,
                                  EndEffectorState, JointCommand)
from control_msgs.msg import (FollowJointTrajectoryAction, FollowJointTrajectoryGoal,
                              FollowJointTrajectoryResult, JointTolerance)
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from .. import liveness
from . import interface as bx


class RobotError(RuntimeError):
    """The robot cannot do what was asked; the message says why, in words for the user."""


class Cancelled(Exception):
    """A motion was stopped on request (the arm stopped where it was)."""


STALLED_CLOCK = 20.0     # wall seconds without the robot's clock moving: the robot is not running


def _wait(condition: Callable[[], bool], timeout: float, period: float = 0.02,
          gone: Optional[Callable[[], None]] = None) -> bool:
    """Until condition() or `timeout` wall seconds (connections, echoes); gone() (raises when
    the other side died) is checked every 0.5 s."""
    deadline = time.monotonic() + timeout
    next_check = time.monotonic() + 0.5
    while not condition():
        if time.monotonic() > deadline or rospy.is_shutdown():
            return condition()
        if gone is not None and time.monotonic() > next_check:
            gone()
            next_check = time.monotonic() + 0.5
        time.sleep(period)
    return True


def went_away(who: str, what: str) -> str:
    return (f"{who} went away during {what}: the robot (or the simulator) stopped or "
            f"restarted, so the arm is where it was left. Check it is running, detect the scene "
            f"and plan again")


class RobotDeadline:
    """`seconds` from now on the robot's clock (see the module docstring). passed() turns true
    at the deadline, or when the clock has not moved for `stall` wall seconds (stalled)."""

    def __init__(self, seconds: float, stall: float = STALLED_CLOCK):
        self.start = rospy.get_time()
        self.end = self.start + seconds
        self.stall = stall
        self._last = self.start
        self._moved_at = time.monotonic()
        self.stalled = False

    def passed(self) -> bool:
        now = rospy.get_time()
        if now != self._last:
            self._last, self._moved_at = now, time.monotonic()
        elif time.monotonic() - self._moved_at > self.stall:
            self.stalled = True
            return True
        return now >= self.end

    def why(self) -> str:
        """What ran out, in words, for an error message."""
        if self.stalled:
            return (f"the robot's clock stopped for {self.stall:.0f} s (is the robot or the "
                    f"simulator running?)")
        return f"in {self.end - self.start:.0f} s of the robot's time"


def _wait_robot(condition: Callable[[], bool], timeout: float, period: float = 0.02,
                gone: Optional[Callable[[], None]] = None) -> bool:
    """Until condition() or `timeout` seconds of the robot's clock (RobotDeadline); gone() as
    in _wait."""
    deadline = RobotDeadline(timeout)
    next_check = time.monotonic() + 0.5
    while not condition():
        if deadline.passed() or rospy.is_shutdown():
            return condition()
        if gone is not None and time.monotonic() > next_check:
            gone()
            next_check = time.monotonic() + 0.5
        time.sleep(period)
    return True


class BaxterRobot:
    """The robot's state, enabling and joint states; `limbs` and `grippers` per side."""

    def __init__(self, namespace: str = bx.DEFAULT_NAMESPACE, auto_enable: bool = True,
                 zero_g_rate: float = 20.0, zero_g_timeout: float = 1.0,
                 gripper_timeout: float = 5.0, state_timeout: float = 5.0):
        self.names = bx.Names(namespace)
        self.auto_enable = auto_enable
        self.state_timeout = state_timeout
        self._lock = threading.Lock()
        self._state: Optional[AssemblyState] = None
        self._positions: Dict[str, float] = {}
        self._velocities: Dict[str, float] = {}
        self._joint_stamp = None
        self._joint_count = 0           # joint-state messages heard so far
        self._driver = ""               # the node publishing the joint states (the driver)
        self._pub_enable = rospy.Publisher(self.names.enable(), Bool, queue_size=1)
        rospy.Subscriber(self.names.state(), AssemblyState, self._on_state, queue_size=1)
        rospy.Subscriber(self.names.joint_states(), JointState, self._on_joints, queue_size=5)
        self.limbs = {s: Limb(self, s, zero_g_rate, zero_g_timeout) for s in bx.SIDES}
        self.grippers = {s: Gripper(self, s, gripper_timeout) for s in bx.SIDES}

    # ---- state ----------------------------------------------------------------------------
    def _on_state(self, msg):
        with self._lock:
            self._state = msg

    def _on_joints(self, msg):
        header = getattr(msg, "_connection_header", None) or {}
        with self._lock:
            self._driver = header.get("callerid", self._driver)
            for n, p in zip(msg.name, msg.position):
                self._positions[n] = p
            for n, v in zip(msg.name, msg.velocity):
                self._velocities[n] = v
            self._joint_stamp = msg.header.stamp
            self._joint_count += 1

    def state(self) -> Optional[AssemblyState]:
        with self._lock:
            return self._state

    def driver_watch(self) -> Optional[liveness.NodeWatch]:
        """A watch on the robot's driver (the node that publishes its joint states) as it is
        now; None before any joint state was heard or while the driver does not answer."""
        with self._lock:
            name = self._driver
        watch = liveness.NodeWatch(name) if name else None
        return watch if watch is not None and watch.known else None

    def driver_check(self, what: str) -> Optional[Callable[[], None]]:
        """A check for long waits: raises RobotError once the robot's driver (the node that
        publishes its joint states) has died or been restarted since this call."""
        with self._lock:
            name = self._driver
        watch = liveness.NodeWatch(name) if name else None
        if watch is None or not watch.known:
            return None

        def check():
            if watch.gone():
                raise RobotError(went_away(f"the robot's driver ({name})", what))
        return check

    def require_driver(self, what: str) -> None:
        """RobotError unless the robot's driver (the node whose joint states we hear) is running
        and has just reported: when it died or is still restarting, its last joint states and
        transforms are stale, and what the caller is about to read from them (a pose to save)
        would describe an arm nobody drives. The wait for a fresh message is on the wall clock
        (a message's arrival, like a connection)."""
        with self._lock:
            name, heard = self._driver, self._joint_count
        if not name:
            return                      # nothing heard yet: joints() says so
        if not liveness.running(name):
            raise RobotError(f"the robot's driver ({name}) is not running, so {what} is not "
                             f"known: the robot (or the simulator) stopped or is restarting. "
                             f"Check it is running and try again")
        if not _wait(lambda: self._joint_count > heard, self.state_timeout):
            raise RobotError(f"the robot's driver ({name}) has sent no joint states for "
                             f"{self.state_timeout:.0f} s, so {what} is not known: it may be "
                             f"restarting. Check it is running and try again")

    def joints(self, side: str) -> List[float]:
        """The side's seven joint angles (shoulder to wrist); RobotError before any state."""
        names = bx.joint_names(side)
        with self._lock:
            missing = [n for n in names if n not in self._positions]
            if missing:
                raise RobotError(f"no joint states for the {side} arm yet "
                                 f"({', '.join(missing)} missing on "
                                 f"{rospy.resolve_name(self.names.joint_states())})")
            return [self._positions[n] for n in names]

    def speeds(self, side: str) -> List[float]:
        with self._lock:
            return [abs(self._velocities.get(n, 0.0)) for n in bx.joint_names(side)]

    def ensure_enabled(self) -> None:
        """Enabled, or RobotError saying what to do. A disabled robot is enabled when
        ~auto_enable (the default); a stopped one (e-stop) never is."""
        topic = rospy.resolve_name(self.names.state())
        if not _wait(lambda: self.state() is not None, self.state_timeout):
            raise RobotError(f"the robot does not report its state on {topic}: is the robot "
                             f"(or the simulator) running?")
        s = self.state()
        if s.enabled:
            return
        if s.stopped:
            raise RobotError("the robot is stopped (e-stop): release the e-stop button, reset "
                             "the robot and enable it")
        if not self.auto_enable:
            raise RobotError("the robot is disabled: enable it (rosrun baxter_tools "
                             "enable_robot.py -e)")
        deadline = time.monotonic() + self.state_timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            self._pub_enable.publish(Bool(True))
            if _wait(lambda: bool(self.state().enabled), 0.3):
                rospy.loginfo("robot enabled")
                return
            if self.state().stopped:
                break
        raise RobotError(f"the robot did not enable in {self.state_timeout:.0f} s "
                         f"({'stopped' if self.state().stopped else 'still disabled'})")


class Limb:
    """One arm: FollowJointTrajectory goals, zero-gravity teaching, holding a position."""

    def __init__(self, robot: BaxterRobot, side: str, zero_g_rate: float,
                 zero_g_timeout: float):
        self.robot = robot
        self.side = side
        self.joint_names = bx.joint_names(side)
        names = robot.names
        self.period = 1.0 / zero_g_rate
        self.zero_g_timeout = zero_g_timeout
        self._pub_cmd = rospy.Publisher(names.joint_command(side), JointCommand, queue_size=10)
        self._pub_timeout = rospy.Publisher(names.command_timeout(side), Float64, queue_size=1,
                                            latch=True)
        self.client = actionlib.SimpleActionClient(names.trajectory(side),
                                                   FollowJointTrajectoryAction)
        self._lock = threading.Lock()
        self._relaxed = False
        self._stream: Optional[threading.Thread] = None

    @property
    def relaxed(self) -> bool:
        return self._relaxed

    def _connected(self, pub, what: str) -> None:
        if not _wait(lambda: pub.get_num_connections() > 0, 2.0):
            raise RobotError(f"nothing listens to the {self.side} arm's {what} "
                             f"({pub.resolved_name}): is the robot running?")

    def relax(self) -> None:
        """Zero-gravity teaching: zero torques streamed until hold() (the robot's gravity
        compensation keeps the arm up; a person moves it freely)."""
        self.robot.ensure_enabled()
        self._connected(self._pub_cmd, "joint command topic")
        self._pub_timeout.publish(Float64(self.zero_g_timeout))
        with self._lock:
            if self._relaxed:
                return
            self._relaxed = True
            self._stream = threading.Thread(target=self._zero_g, daemon=True,
                                            name=f"zero-g {self.side}")
            self._stream.start()

    def _zero_g(self):
        msg = JointCommand(mode=bx.TORQUE_MODE, command=[0.0] * 7, names=self.joint_names)
        while not rospy.is_shutdown():
            with self._lock:
                if not self._relaxed:
                    return
                self._pub_cmd.publish(msg)
            time.sleep(self.period)

    def hold(self, joints: Optional[List[float]] = None) -> None:
        """Hold the arm where it is (or at `joints`): ends zero-g at once, as the SDK's
        exit_control_mode does (a position command at the current angles)."""
        state = self.robot.state()
        if not self._relaxed and state is not None and not state.enabled:
            return                   # nothing to end, and a disabled robot takes no command
        q = list(joints) if joints is not None else self.robot.joints(self.side)
        self._connected(self._pub_cmd, "joint command topic")
        with self._lock:
            self._relaxed = False
            self._pub_cmd.publish(JointCommand(mode=bx.POSITION_MODE, command=q,
                                               names=self.joint_names))
        if self._stream is not None:
            self._stream.join(timeout=1.0)
            self._stream = None

    def follow(self, joint_names, points, should_stop: Callable[[], bool],
               margin: float = 10.0, goal_tolerance: float = 0.005,
               goal_time_tolerance: float = 2.0) -> None:
        """Run one trajectory to its end; `points` have positions, velocities, accelerations
        and time (s from start). Raises Cancelled when should_stop() turns true (the arm stops
        where it is) and RobotError when the motion fails, saying why."""
        if self._relaxed:
            self.hold()
        self.robot.ensure_enabled()
        if not self.client.wait_for_server(rospy.Duration(2.0)):
            raise RobotError(f"the {self.side} arm's trajectory server is not running "
                             f"({rospy.resolve_name(self.robot.names.trajectory(self.side))})")
        traj = JointTrajectory()
        traj.joint_names = list(joint_names)
        for p in points:
            traj.points.append(JointTrajectoryPoint(
                positions=p.positions, velocities=p.velocities, accelerations=p.accelerations,
                time_from_start=rospy.Duration.from_sec(p.time)))
        goal = FollowJointTrajectoryGoal(trajectory=traj)
        # the keyframe is reached when every joint is within goal_tolerance (the default of a
        # driver may be loose: 0.02 rad at the shoulder is 2 cm at the gripper)
        goal.goal_tolerance = [JointTolerance(name=n, position=goal_tolerance)
                               for n in joint_names]
        goal.goal_time_tolerance = rospy.Duration.from_sec(goal_time_tolerance)
        server = liveness.server_node(self.client)
        watch = liveness.NodeWatch(server) if server else None
        self.client.send_goal(goal)
        deadline = RobotDeadline(points[-1].time + margin)
        next_check = time.monotonic() + 0.5
        while not rospy.is_shutdown():
            if self.client.wait_for_result(rospy.Duration(0.02)):
                break
            if should_stop():
                self.client.cancel_goal()
                self.client.wait_for_result(rospy.Duration(2.0))
                raise Cancelled()
            if watch is not None and time.monotonic() > next_check:
                next_check = time.monotonic() + 0.5
                if watch.gone():
                    raise RobotError(went_away(f"the {self.side} arm's trajectory server "
                                               f"({server})", "the motion"))
            if deadline.passed():
                self.client.cancel_goal()
                raise RobotError(f"the {self.side} arm did not finish its motion "
                                 f"({points[-1].time:.1f} s long) {deadline.why()}")
            time.sleep(0.02)
        res = self.client.get_result()
        if res is None:
            raise RobotError(f"the {self.side} arm's trajectory ended without a result "
                             f"({self.client.get_goal_status_text()})")
        if res.error_code != FollowJointTrajectoryResult.SUCCESSFUL:
            raise RobotError(f"the {self.side} arm failed: "
                             f"{res.error_string or res.error_code}")

    def wait_still(self, timeout: float = 1.5, speed: float = 0.02) -> None:
        """Until the arm's joints are (almost) at rest, so the next motion starts from where
        the arm really is."""
        _wait_robot(lambda: max(self.robot.speeds(self.side) or [0.0]) < speed, timeout)


class Gripper:
    """One end effector through its command/state/properties topics."""

    def __init__(self, robot: BaxterRobot, side: str, timeout: float):
        self.robot = robot
        self.side = side
        self.timeout = timeout
        names = robot.names
        self._lock = threading.Lock()
        self._state: Optional[EndEffectorState] = None
        self._properties: Optional[EndEffectorProperties] = None
        self._sequence = 0
        self._echoes = True
        self._pub = rospy.Publisher(names.gripper(side, "command"), EndEffectorCommand,
                                    queue_size=10)
        rospy.Subscriber(names.gripper(side, "state"), EndEffectorState, self._on_state,
                         queue_size=1)
        rospy.Subscriber(names.gripper(side, "properties"), EndEffectorProperties,
                         self._on_properties, queue_size=1)

    def _on_state(self, msg):
        with self._lock:
            self._state = msg

    def _on_properties(self, msg):
        with self._lock:
            self._properties = msg

    def state(self) -> Optional[EndEffectorState]:
        with self._lock:
            return self._state

    def kind(self) -> int:
        """EndEffectorProperties.ui_type (ELECTRIC_GRIPPER, SUCTION_CUP_GRIPPER, ...)."""
        topic = rospy.resolve_name(self.robot.names.gripper(self.side, "properties"))
        if not _wait(lambda: self._properties is not None and self._state is not None,
                     self.robot.state_timeout):
            raise RobotError(f"the {self.side} gripper does not report itself on {topic}")
        return self._properties.ui_type

    def _send(self, command: str, args: str, done: Callable[[EndEffectorState], bool]
              ) -> EndEffectorState:
        """Publish a command and wait until the gripper has handled it and done() holds."""
        if not _wait(lambda: self._pub.get_num_connections() > 0, 2.0):
            raise RobotError(f"nothing listens to the {self.side} gripper's commands "
                             f"({self._pub.resolved_name})")
        gone = self.robot.driver_check(f"the {self.side} gripper's '{command}'")
        with self._lock:
            self._sequence += 1
            seq = self._sequence
            hw_id = self._state.id
        msg = EndEffectorCommand(id=hw_id, command=command, args=args, sender=rospy.get_name(),
                                 sequence=seq)
        self._pub.publish(msg)

        def handled():
            s = self.state()
            return s.command_sequence == seq and s.command_sender == msg.sender
        if self._echoes and not _wait(handled, 1.0, gone=gone):
            self._pub.publish(msg)
            if not _wait(handled, 1.0, gone=gone):
                # a gripper that does not echo commands: settle on its state alone from now on
                self._echoes = False
                rospy.logwarn("the %s gripper does not echo command sequences; waiting on its "
                              "state only", self.side)
        if not self._echoes:
            time.sleep(0.2)
        if not _wait_robot(lambda: done(self.state()), self.timeout, gone=gone):
            s = self.state()
            raise RobotError(f"the {self.side} gripper did not finish '{command}' in "
                             f"{self.timeout:.0f} s of the robot's time (position "
                             f"{s.position:.0f} %, "
                             f"moving {s.moving == bx.STATE_TRUE})")
        s = self.state()
        if s.error == bx.STATE_TRUE:
            raise RobotError(f"the {self.side} gripper reports an error after '{command}'")
        return s

    def calibrate(self) -> None:
        self._send(bx.CMD_CALIBRATE, "",
                   lambda s: s.calibrated == bx.STATE_TRUE and s.moving != bx.STATE_TRUE)

    def command(self, action: str, position: float = 0.0) -> Optional[bool]:
        """open, close or position (electric, 0-100); returns whether it holds something
        afterwards (None when the gripper cannot sense it)."""
        kind = self.kind()
        self.robot.ensure_enabled()
        try:
            cmd, args = bx.command_args(kind, action, position)
        except bx.CommandError as exc:
            raise RobotError(f"the {self.side} gripper: {exc}") from None
        if kind == bx.ELECTRIC_GRIPPER:
            if self.state().calibrated != bx.STATE_TRUE:
                self.calibrate()
            s = self._send(cmd, args, lambda s: s.moving != bx.STATE_TRUE)
        elif action == "close":
            s = self._send(cmd, args, lambda s: s.gripping == bx.STATE_TRUE or
                           s.missed == bx.STATE_TRUE)
        else:
            s = self._send(cmd, args, lambda s: s.gripping != bx.STATE_TRUE)
        if s.gripping == bx.STATE_UNKNOWN:
            return None
        return s.gripping == bx.STATE_TRUE
