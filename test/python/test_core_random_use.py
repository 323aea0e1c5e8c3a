"""Random use of the teaching core: a model-based (Hypothesis stateful) test that drives the
core's public operations, the ones the services expose, in random order with random and
malformed arguments, as people at the GUI click in any order.

After every step it checks what a user relies on:
- no internal error: every operation returns a reply or refuses with a CoreError /
  DomainError / InputError (what the node turns into success=false and a message the user can
  act on), and a refusal's message is not empty;
- the database reloads into the same session: a second core opened on the same file (as after
  a crash or a respawn) has the same actions, problems, open action and problem, demonstration
  in progress, object names and world;
- the store's integrity check passes.
And at the steps that make them: every plan the core offers passes the independent plan check
(iropro_validate_plan, which does not share the planner's parser), and an export re-imports
into a fresh database as an equal domain and problems.

The planner is the real one (iropro_ff, the binary the planner node wraps) when it is built,
else the tests' breadth-first search. Runs are derandomised (the same sequences every run, so
the test cannot be flaky) and long: IROPRO_RANDOM_EXAMPLES x IROPRO_RANDOM_STEPS steps (defaults
40 x 60 = 2400 steps). Sequences it found that failed are kept below as regular tests.
"""
import collections
import math
import os
import shutil
import subprocess
import tempfile

import pytest

hypothesis = pytest.importorskip("hypothesis")
from core_helpers import (CELL, TableWorld, breadth_first_planner, ff_binary,  # noqa: E402
                          ff_cli_planner, make_core, tool_above)
from hypothesis import HealthCheck, Phase, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.stateful import (RuleBasedStateMachine, initialize, invariant,  # noqa: E402
                                 rule)

from iropro import pddl, yamlio  # noqa: E402
from iropro.core import serialize  # noqa: E402
from iropro.core import solving as S  # noqa: E402
from iropro.core.errors import CoreError  # noqa: E402
from iropro.core.execution import ExecutionResult  # noqa: E402
from iropro.domain import DomainError  # noqa: E402

REFUSALS = (CoreError, DomainError, yamlio.InputError)
EXAMPLES = int(os.environ.get("IROPRO_RANDOM_EXAMPLES", "40"))
STEPS = int(os.environ.get("IROPRO_RANDOM_STEPS", "60"))
FF = ff_binary()
VALIDATE = ff_binary("iropro_validate_plan")

POSITIONS = sorted(CELL.positions)
TYPES = sorted(CELL.types.parents)
OBJECTS = [f"obj{i}" for i in range(1, 5)]
# names the user might type: good ones, case variants, and malformed ones
GOOD_NAMES = st.sampled_from(["", "move-left", "move-right", "p1", "P1", "swap", "a-b_2"])
BAD_NAMES = st.one_of(st.sampled_from([" ", "move vacuum", "2go", "not", "and", "(move)", "é",
                                       "x" * 300, "obj1", "a\nb", "a;drop table actions"]),
                      st.text(max_size=12))
NAMES = st.one_of(GOOD_NAMES, GOOD_NAMES, GOOD_NAMES, BAD_NAMES)
ARMS = st.sampled_from(["left", "right", "", "middle", "LEFT"])
WORDS = st.sampled_from(OBJECTS + POSITIONS + TYPES + ["?obj", "?from", "obj", "from", "to",
                                                       "it", "", "is", "not"])
PREDS = st.sampled_from(["is on", "is clear", "is not on", "is not clear", "is a", "is in",
                         "holds", "", "is on top of"])
GOALS = st.builds(lambda a, b: f"{a} is on {b}", st.sampled_from(OBJECTS),
                  st.sampled_from(POSITIONS + OBJECTS))
FACTS = st.one_of(GOALS, GOALS, st.builds(lambda a, p, b: f"{a} {p} {b}".strip(), WORDS, PREDS,
                                          WORDS), st.text(max_size=30))
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0.0, -1.0, 0.5, 5.0, 1e9, 1e-9, float("nan"),
                                     float("inf"), -float("inf")]))


STATS = collections.Counter()      # what the random runs did (IROPRO_RANDOM_STATS=1 prints it)


class RecordingPlanner:
    """The planner as the core calls it, keeping its last reply: the planner's own plan is in
    the planning task's names (reach-aware, objects renamed: core/planning_task.py), the plan the
    core offers in the user's; both are checked."""

    def __init__(self, planner):
        self.planner = planner
        self.last = None

    def __call__(self, domain_pddl, problem_pddl, time_limit, **options):
        self.last = None
        self.last = self.planner(domain_pddl, problem_pddl, time_limit, **options)
        return self.last


def _planner():
    return RecordingPlanner(ff_cli_planner(FF) if FF else breadth_first_planner(5000))


def _validate(domain_pddl, problem_pddl, steps, what):
    tmp = tempfile.mkdtemp(prefix="iropro-validate-")
    try:
        paths = [os.path.join(tmp, n) for n in ("domain.pddl", "problem.pddl", "plan")]
        plan = "".join(f"({a} {' '.join(args)})\n" for a, args in steps)
        for p, text in zip(paths, (domain_pddl, problem_pddl, plan)):
            with open(p, "w") as f:
                f.write(text)
        run = subprocess.run([VALIDATE] + paths, capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, f"{what} fails the plan check: {run.stdout}{run.stderr}\n" \
                                    f"{plan}"
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def snapshot(core):
    """What a user would see of the session after reopening the database."""
    st_ = core.store
    d = core.domain_name
    return {
        "actions": {n: st_.get_action(d, n) for n in st_.action_names(d)},
        "problems": {n: st_.get_problem(d, n) for n in st_.problem_names(d)},
        "current": (core.current_action, core.current_problem),
        "recorder": serialize.recorder_to(core.recorder),
        "tracker": core.tracker.to_dict(),
        "world": serialize.state_to(core.world),
    }


def check_plan(core, name, sol):
    """The independent validator accepts the planner's plan for the task the core gave it (the
    reach facts included), and the plan the core offers for the user's own domain and problem."""
    if VALIDATE is None or sol.outcome != S.PLAN_FOUND:
        return
    reply = core.solver.planner.last
    assert reply is not None and reply.steps, "a plan found without the planner's reply"
    _validate(sol.domain_pddl, sol.problem_pddl, reply.steps, "the planner's plan")
    problem = core._problem(name or core.current_problem)
    _validate(pddl.write_domain(core.domain()), pddl.write_problem(problem),
              [(s.action, s.args) for s in sol.steps], "the plan the core offers")


class CoreInRandomUse(RuleBasedStateMachine):
    def __init__(self):
        super().__init__()
        self.tmp = tempfile.mkdtemp(prefix="iropro-random-")
        self.path = os.path.join(self.tmp, "iropro.db")
        self.world = TableWorld([("base", "posA"), ("cube", "posB")])
        self.core = self._open()
        self.calls = 0
        self.refusals = 0

    def _open(self):
        core = make_core(self.path, self.world)
        old = core.solver           # the same settings, the real planner (optimal mode too)
        core.solver = S.Solver(_planner(), old.hints, old.time_limit, old.optimal_objects,
                               old.optimal_positions, old.optimal_time_limit)
        return core

    def teardown(self):
        STATS["runs"] += 1
        STATS["actions generated"] += sum(
            bool(self.core.store.get_action(self.core.domain_name, n).get("effects"))
            for n in self.core.store.action_names(self.core.domain_name))
        if os.environ.get("IROPRO_RANDOM_STATS"):
            print("random use:", dict(sorted(STATS.items())))
        self.core.store.close() if hasattr(self.core.store, "close") else None
        shutil.rmtree(self.tmp, ignore_errors=True)

    def call(self, fn, *args, **kwargs):
        """One user operation: a reply, or a refusal that says why; anything else is a bug."""
        self.calls += 1
        STATS["steps"] += 1
        try:
            reply = fn(*args, **kwargs)
        except REFUSALS as exc:
            STATS["refused"] += 1
            self.refusals += 1
            assert str(exc).strip(), f"{fn.__name__}{args} refused with an empty message"
            return None
        assert reply is not None
        assert isinstance(reply.message, str) and reply.message
        return reply

    @initialize(taught=st.sampled_from(["", "right", "right", "left"]))
    def start_from(self, taught):
        """Most runs start where a user would after the first lesson: one move taught."""
        if taught:
            self.demonstrate_a_move(taught, "obj1", "posC")

    # ---- the user at the table ------------------------------------------------------------
    @rule(arm=st.sampled_from(["left", "right"]), where=st.sampled_from(OBJECTS + POSITIONS),
          height=st.sampled_from([0.0, 0.04, 0.1, 0.15, 0.3]))
    def move_hand(self, arm, where, height):
        lm = (self.core.world.landmarks.get(where) if self.core.world else None)
        if lm is not None:
            self.world.move_hand(arm, tool_above(lm, height))

    @rule(box=st.sampled_from(["b0", "b1"]), pos=st.sampled_from(POSITIONS))
    def user_moves_a_box(self, box, pos):
        if not self.world.held and box in self.world.boxes:
            self.world.boxes[box][1:4] = [*CELL.positions[pos], self.world.boxes[box][3]]

    @rule(fail=st.booleans())
    def perception_fails(self, fail):
        self.world.fail_detect = fail

    # ---- world and actions ----------------------------------------------------------------
    @rule()
    def detect_world(self):
        self.call(self.core.detect_world)

    @rule(name=NAMES, arm=ARMS)
    def add_action(self, name, arm):
        self.call(self.core.add_action, name, arm)

    @rule(op=st.sampled_from(["open_action", "save_action", "quit_action", "delete_action",
                              "generate_action", "replay_demo"]), name=NAMES)
    def action_op(self, op, name):
        self.call(getattr(self.core, op), name)

    @rule(op=st.sampled_from(["rename_action", "copy_action", "rename_problem",
                              "copy_problem"]), name=NAMES, new=NAMES)
    def rename_or_copy(self, op, name, new):
        self.call(getattr(self.core, op), name, new)

    @rule(name=NAMES, which=st.sampled_from(["before", "after", "precondition", "effect", "",
                                             "during"]))
    def detect_conditions(self, name, which):
        self.call(self.core.detect_conditions, name, which)

    @rule(name=NAMES, arm=ARMS)
    def start_demo(self, name, arm):
        self.call(self.core.start_demo, name, arm)

    @rule(arm=ARMS, reference=st.one_of(st.just(""), WORDS))
    def save_pose(self, arm, reference):
        self.call(self.core.save_pose, arm, reference)

    @rule(arm=ARMS, command=st.sampled_from(["open", "close", "", "grab"]),
          position=st.one_of(st.just(0.0), st.just(100.0), NUMBERS))
    def gripper(self, arm, command, position):
        self.call(self.core.gripper, arm, command, position)

    @rule()
    def stop_demo(self):
        self.call(self.core.stop_demo)

    @rule(arm=st.sampled_from(["left", "right"]), obj=st.sampled_from(OBJECTS),
          dest=st.sampled_from(POSITIONS))
    def demonstrate_a_move(self, arm, obj, dest):
        """A whole demonstration as the GUI drives it, so that there are real actions to plan
        with (random clicks alone rarely make one)."""
        name = f"move-{arm}"
        if name not in self.core.store.action_names(self.core.domain_name):
            if self.call(self.core.add_action, name, arm) is None:
                return
        start = self.call(self.core.start_demo, name, arm)
        if start is None or obj not in start.state.landmarks or dest not in start.state.landmarks:
            return
        o, d = start.state.landmarks[obj], start.state.landmarks[dest]
        for pose in (tool_above(o, 0.10), tool_above(o, 0.0)):
            self.world.move_hand(arm, pose)
            self.call(self.core.save_pose, arm)
        self.call(self.core.gripper, arm, "close")
        for pose in (tool_above(o, 0.15), tool_above(d, 0.12), tool_above(d, 0.04)):
            self.world.move_hand(arm, pose)
            self.call(self.core.save_pose, arm)
        self.call(self.core.gripper, arm, "open")
        self.world.move_hand(arm, tool_above(d, 0.14))
        self.call(self.core.save_pose, arm)
        if self.call(self.core.stop_demo) is not None:
            self.call(self.core.generate_action, name)

    @rule(name=NAMES, section=st.sampled_from(["precondition", "effect", "preconditions",
                                               "", "goal"]),
          fact=FACTS, op=st.sampled_from(["add", "delete", "remove", ""]))
    def edit_condition(self, name, section, fact, op):
        self.call(self.core.edit_condition, name, section, fact, op)

    @rule(name=NAMES, parameter=st.one_of(WORDS, st.text(max_size=5)),
          new_type=st.one_of(st.sampled_from(TYPES), st.text(max_size=6)))
    def change_parameter_type(self, name, parameter, new_type):
        self.call(self.core.change_parameter_type, name, parameter, new_type)

    # ---- problems ---------------------------------------------------------------------------
    @rule(name=NAMES)
    def add_problem(self, name):
        self.call(self.core.add_problem, name)

    @rule(op=st.sampled_from(["open_problem", "save_problem", "quit_problem", "delete_problem",
                              "show_hints", "describe"]), name=NAMES)
    def problem_op(self, op, name):
        self.call(getattr(self.core, op), name)

    @rule(name=NAMES, use_model=st.booleans())
    def detect_initial_state(self, name, use_model):
        self.call(self.core.detect_initial_state, name, use_model)

    @rule(which=st.sampled_from(["edit_goal", "edit_initial_state"]), name=NAMES, fact=FACTS,
          op=st.sampled_from(["add", "delete", "remove", ""]))
    def edit_problem(self, which, name, fact, op):
        self.call(getattr(self.core, which), name, fact, op)

    @rule(name=NAMES, obj=st.one_of(WORDS, st.text(max_size=5)),
          new_type=st.one_of(st.sampled_from(TYPES), st.text(max_size=6)))
    def change_object_type(self, name, obj, new_type):
        self.call(self.core.change_object_type, name, obj, new_type)

    @rule(name=GOOD_NAMES, goals=st.lists(GOALS, min_size=1, max_size=3),
          use_model=st.booleans())
    def pose_and_solve_a_problem(self, name, goals, use_model):
        """A whole problem as the GUI poses one (random clicks alone rarely get that far)."""
        if name and name not in self.core.store.problem_names(self.core.domain_name):
            if self.call(self.core.add_problem, name) is None:
                return
        if self.call(self.core.detect_initial_state, name, use_model) is None:
            return
        for g in goals:
            self.call(self.core.edit_goal, name, g, "add")
        self.solve(name, 10.0)
        self.execute(name, use_model)

    @rule(name=NAMES, time_limit=st.one_of(st.sampled_from([0.0, 2.0, 10.0]),
                                           st.sampled_from([0.0, 5.0]), NUMBERS))
    def solve(self, name, time_limit):
        r = self.call(self.core.solve, name, time_limit)
        if r is not None:
            assert r.solution.message, "a solve's answer must say what happened"
            STATS["solve: " + r.solution.outcome] += 1
            check_plan(self.core, name, r.solution)

    @rule(name=NAMES, check=st.booleans())
    def execute(self, name, check):
        self.calls += 1
        try:
            result = self.core.execute(name, check_perception=check)
        except REFUSALS as exc:
            assert str(exc).strip()
            return
        assert isinstance(result, ExecutionResult)
        STATS["executed: " + ("succeeded" if result.success else "failed")] += 1
        assert result.message, "an execution's result must say how it ended"
        assert not self.core.busy

    @rule()
    def stop(self):
        self.call(self.core.stop)

    # ---- persistence and transfer -----------------------------------------------------------
    @rule()
    def restart(self):
        """The core process dies and respawns on the same database."""
        self.core = self._open()

    @rule(fmt=st.sampled_from(["json", "pddl"]))
    def export_and_reimport(self, fmt):
        out = os.path.join(self.tmp, f"export-{self.calls}" + (".json" if fmt == "json" else ""))
        r = self.call(self.core.export, out, fmt)
        if r is None:
            return
        fresh = make_core(os.path.join(self.tmp, f"fresh-{self.calls}.db"), self.world)
        imported = self.call(fresh.import_, r.files, fmt)
        d = self.core.domain_name
        if not r.files or imported is None:
            assert self.core.store.action_names(d) == [] or fmt == "pddl", \
                f"the export {r.files} did not re-import"
            return
        mine, theirs = self.core.domain(), fresh.domain()
        assert sorted(a.name for a in mine.actions) == sorted(a.name for a in theirs.actions)
        for a in mine.actions:
            b = theirs.action(a.name)
            assert set(a.preconditions) == set(b.preconditions), a.name
            assert set(a.effects) == set(b.effects), a.name
            assert a.parameters == b.parameters, a.name
            if fmt == "json":
                assert serialize.action_to(a) == serialize.action_to(b), a.name
        assert self.core.store.problem_names(d) == fresh.store.problem_names(d)
        for n in self.core.store.problem_names(d):
            p, q = self.core._problem(n), fresh._problem(n)
            assert set(p.init) == set(q.init) and set(p.goal) == set(q.goal), n
            assert p.objects == q.objects, n

    @rule(path=st.sampled_from(["", "/nonexistent/x.json", "/dev/null", "/etc/hostname",
                                "/bin/sh"]), fmt=st.sampled_from(["", "json", "pddl", "yaml"]))
    def import_bad_files(self, path, fmt):
        self.call(self.core.import_, [path], fmt)

    # ---- invariants ---------------------------------------------------------------------------
    @invariant()
    def database_reloads_into_the_same_session(self):
        again = make_core(self.path, self.world)
        assert snapshot(again) == snapshot(self.core)

    @invariant()
    def store_is_intact(self):
        assert self.core.store.integrity() == "ok"


CoreInRandomUse.TestCase.settings = settings(
    max_examples=EXAMPLES, stateful_step_count=STEPS, derandomize=True, database=None,
    deadline=None, print_blob=True,
    phases=[p for p in Phase
            if p != Phase.shrink or os.environ.get("IROPRO_RANDOM_SHRINK", "1") != "0"],
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                           HealthCheck.data_too_large])
test_core_in_random_use = CoreInRandomUse.TestCase


def test_the_machine_really_plans():
    """The random test is only worth its run if plans are found and checked: one scripted
    sequence through the same machine (a regular test of the rules themselves)."""
    assert FF is None or VALIDATE is not None, "iropro_ff is built but its validator is not"
    m = CoreInRandomUse()
    try:
        m.detect_world()
        m.demonstrate_a_move("right", "obj1", "posC")
        assert "move-right" in m.core.store.action_names(m.core.domain_name)
        m.add_problem("p1")
        m.detect_initial_state("p1", False)
        m.edit_problem("edit_goal", "p1", "obj1 is on posM", "add")
        r = m.call(m.core.solve, "p1", 10.0)
        assert r.solution.outcome == S.PLAN_FOUND, r.solution.message
        check_plan(m.core, "p1", r.solution)
        m.execute("p1", True)
        m.export_and_reimport("json")
        m.export_and_reimport("pddl")
        m.database_reloads_into_the_same_session()
    finally:
        m.teardown()


@pytest.mark.parametrize("limit", [float("nan"), float("inf"), -float("inf"), 1e300, -5.0])
def test_solve_with_an_out_of_range_time_limit(limit):
    """Found by the random test: a NaN or infinite time limit reached the planner's command
    line (and subprocess's timeout) as it was. Out-of-range limits are refused or use the
    default, and the answer says what happened."""
    m = CoreInRandomUse()
    try:
        m.demonstrate_a_move("right", "obj1", "posC")
        m.add_problem("p1")
        m.detect_initial_state("p1", False)
        m.edit_problem("edit_goal", "p1", "obj1 is on posM", "add")
        try:
            r = m.core.solve("p1", limit)
        except REFUSALS as exc:
            assert "time_limit must be from 0" in str(exc) and math.isfinite(limit) is False \
                or limit < 0 or limit > 3600
            return
        assert r.solution.outcome == S.PLAN_FOUND, r.solution.message
    finally:
        m.teardown()


def test_found_a_gripper_on_an_unknown_arm():
    """Found by the random test: gripper(arm='middle') reached the robot (KeyError there)."""
    m = CoreInRandomUse()
    try:
        for call in (lambda: m.core.gripper("middle", "close"),
                     lambda: m.core.add_action("x", "LEFT"),
                     lambda: m.core.gripper("left", "close", float("nan")),
                     lambda: m.core.gripper("left", "open", 250.0)):
            with pytest.raises(CoreError, match="arm must be left or right|gripper position"):
                call()
    finally:
        m.teardown()


def test_found_import_of_a_binary_file():
    """Found by the random test: importing /bin/sh raised UnicodeDecodeError."""
    m = CoreInRandomUse()
    try:
        for fmt in ("", "json", "pddl"):
            with pytest.raises(CoreError, match=r"/bin/sh:\d+: not UTF-8 text|NUL bytes"):
                m.core.import_(["/bin/sh"], fmt)
    finally:
        m.teardown()


@pytest.mark.parametrize("fail_at,expected", [(1, "before step 1: cannot check the scene"),
                                              (2, "the scene cannot be checked")])
def test_perception_dying_at_an_execution_check_ends_it_with_the_reason(fail_at, expected):
    """What faults.test cannot force (perception usually respawns in time): the check before
    or after a step finds perception gone; the execution ends saying so, not with an error."""
    m = CoreInRandomUse()
    try:
        m.demonstrate_a_move("right", "obj1", "posC")
        m.add_problem("p1")
        m.detect_initial_state("p1", False)
        m.edit_problem("edit_goal", "p1", "obj1 is on posM", "add")
        assert m.core.solve("p1", 10.0).solution.outcome == S.PLAN_FOUND
        real, calls = m.world.detect, []

        def detect(expected=()):
            calls.append(1)
            if len(calls) >= fail_at:
                raise CoreError("perception is not running: no service /tabletop_segmentation")
            return real(expected)
        m.world.detect = detect
        result = m.core.execute("p1", check_perception=True)
        assert not result.success
        assert expected in result.message and "perception is not running" in result.message
        assert not m.core.busy
        m.world.detect = real
        assert m.core.detect_world().state is not None      # and the user can go on
    finally:
        m.teardown()
