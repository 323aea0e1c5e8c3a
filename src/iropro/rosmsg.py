"""Conversions between the plain-Python vocabulary (iropro.domain) and iropro's ROS messages.

Kept in one place so that every node converts the same way; importing this module needs the
generated messages (a built workspace) but no running master.
"""
from __future__ import annotations

from typing import Iterable, List

from geometry_msgs.msg import Pose, PoseStamped
from std_msgs.msg import ColorRGBA

from iropro import msg as M
from iropro.domain import (ActionModel, KEYFRAME_GRIPPER, KEYFRAME_POSE, Keyframe, Landmark,
                           Parameter, PlanStep, Predicate, Problem, WorldState)


# geometry ------------------------------------------------------------------------------------
def pose_msg(position, orientation) -> Pose:
    p = Pose()
    p.position.x, p.position.y, p.position.z = position
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = orientation
    return p


def pose_tuple(p: Pose):
    return ((p.position.x, p.position.y, p.position.z),
            (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w))


# landmarks -----------------------------------------------------------------------------------
def landmark_to_msg(lm: Landmark) -> M.Landmark:
    m = M.Landmark()
    m.name, m.kind, m.type = lm.name, lm.kind, lm.type
    m.pose = PoseStamped()
    m.pose.header.frame_id = lm.frame
    m.pose.pose = pose_msg(lm.position, lm.orientation)
    m.size.x, m.size.y, m.size.z = lm.size
    m.color = ColorRGBA(*lm.color)
    m.point_count = int(lm.point_count)
    return m


def landmark_from_msg(m: M.Landmark) -> Landmark:
    position, orientation = pose_tuple(m.pose.pose)
    return Landmark(m.name, m.kind, m.type, position, orientation, (m.size.x, m.size.y, m.size.z),
                    (m.color.r, m.color.g, m.color.b, m.color.a), m.pose.header.frame_id or "base",
                    m.point_count)


# facts ---------------------------------------------------------------------------------------
def predicate_to_msg(p: Predicate) -> M.Predicate:
    return M.Predicate(name=p.name, args=list(p.args), negated=p.negated)


def predicate_from_msg(m: M.Predicate) -> Predicate:
    return Predicate(m.name, tuple(m.args), bool(m.negated))


def predicates_to_msg(ps: Iterable[Predicate]) -> List[M.Predicate]:
    return [predicate_to_msg(p) for p in ps]


def predicates_from_msg(ms) -> List[Predicate]:
    return [predicate_from_msg(m) for m in ms]


def world_state_to_msg(s: WorldState) -> M.WorldState:
    m = M.WorldState()
    m.header.frame_id = "base"
    m.landmarks = [landmark_to_msg(lm) for lm in s.landmarks.values()]
    m.facts = predicates_to_msg(s.facts)
    m.fact_reasons = [s.reason(f) for f in s.facts]
    return m


def world_state_from_msg(m: M.WorldState) -> WorldState:
    facts = predicates_from_msg(m.facts)
    reasons = dict(zip(facts, m.fact_reasons)) if len(m.fact_reasons) == len(facts) else {}
    return WorldState([landmark_from_msg(lm) for lm in m.landmarks], facts, reasons)


# actions -------------------------------------------------------------------------------------
def keyframe_to_msg(k: Keyframe) -> M.Keyframe:
    m = M.Keyframe()
    m.arm = k.arm
    m.kind = M.Keyframe.KIND_POSE if k.kind == KEYFRAME_POSE else M.Keyframe.KIND_GRIPPER
    m.reference = k.reference
    m.pose = pose_msg(k.position, k.orientation)
    m.joint_seed = list(k.joint_seed)
    m.gripper_command = k.gripper_command
    m.gripper_position = float(k.gripper_position)
    return m


def keyframe_from_msg(m: M.Keyframe) -> Keyframe:
    position, orientation = pose_tuple(m.pose)
    kind = KEYFRAME_POSE if m.kind == M.Keyframe.KIND_POSE else KEYFRAME_GRIPPER
    return Keyframe(m.arm, kind, m.reference, position, orientation, tuple(m.joint_seed),
                    m.gripper_command, m.gripper_position)


def action_to_msg(a: ActionModel) -> M.ActionModel:
    return M.ActionModel(name=a.name,
                         parameters=[M.Parameter(name=p.name, type=p.type) for p in a.parameters],
                         preconditions=predicates_to_msg(a.preconditions),
                         effects=predicates_to_msg(a.effects), arm=a.arm,
                         keyframes=[keyframe_to_msg(k) for k in a.keyframes])


def action_from_msg(m: M.ActionModel) -> ActionModel:
    return ActionModel(m.name, [Parameter(p.name, p.type) for p in m.parameters],
                       predicates_from_msg(m.preconditions), predicates_from_msg(m.effects),
                       m.arm, [keyframe_from_msg(k) for k in m.keyframes])


# problems and plans --------------------------------------------------------------------------
def problem_to_msg(p: Problem) -> M.Problem:
    objects = []
    for name, t in p.objects.items():
        lm = p.landmarks.get(name)
        if lm is None:
            kind = "position" if t == "position" else "object"
            lm = Landmark(name, kind, t)
        objects.append(landmark_to_msg(lm))
    return M.Problem(name=p.name, objects=objects, init=predicates_to_msg(p.init),
                     goal=predicates_to_msg(p.goal))


def problem_from_msg(m: M.Problem, domain: str = "iropro") -> Problem:
    lms = [landmark_from_msg(o) for o in m.objects]
    return Problem(m.name, domain, {lm.name: lm.type for lm in lms},
                   predicates_from_msg(m.init), predicates_from_msg(m.goal),
                   {lm.name: lm for lm in lms})


def plan_step_to_msg(s: PlanStep) -> M.PlanStep:
    return M.PlanStep(action=s.action, args=list(s.args), text=s.text)


def plan_step_from_msg(m: M.PlanStep) -> PlanStep:
    return PlanStep(m.action, tuple(m.args), m.text)
