"""The independent plan validator (tools/validate_plan.py), and iropro_ff's plans checked by it.

The validator shares nothing with the planner: these tests pin its semantics on small tasks
checked by hand (preconditions, types, deletes before adds, the goal, the thesis's habits, bad
input with its place), then run every search configuration of iropro_ff on the thesis tasks, a
few IPC fixtures and the smaller generated tabletop tasks, and check each plan with it.
"""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import tabletop_families  # noqa: E402
import validate_plan as vp  # noqa: E402

DATA = os.path.join(ROOT, "test", "data")

CORRIDOR = """(define (domain corridor) (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?l - place) (next ?a ?b - place) (visited ?l - place))
  (:action walk :parameters (?a ?b - place) :precondition (and (at ?a) (next ?a ?b))
    :effect (and (at ?b) (visited ?b) (not (at ?a)))))"""
PROBLEM = """(define (problem c) (:domain corridor) (:objects l0 l1 l2 - place)
  (:init (at l0) (next l0 l1) (next l1 l2)) (:goal (and (at l2) (visited l1))))"""


def read(rel):
    with open(os.path.join(DATA, rel)) as f:
        return f.read()


def test_a_valid_plan_in_any_of_the_usual_formats():
    for plan in ("(walk l0 l1)\n(walk l1 l2)\n",
                 "0: (WALK L0 L1)\n1: (walk l1 l2)\n; cost = 2 (unit cost)\n",
                 "step    0: (walk l0 l1)\n        1: (walk l1 l2)\n"):
        r = vp.validate(CORRIDOR, PROBLEM, plan)
        assert r.valid, r.message
        assert r.steps == 2


def test_what_is_wrong_and_at_which_step():
    r = vp.validate(CORRIDOR, PROBLEM, "(walk l1 l2)\n")
    assert not r.valid
    assert r.message == "step 1 (walk l1 l2) (plan:1): precondition (at l1) does not hold"
    r = vp.validate(CORRIDOR, PROBLEM, "(walk l0 l1)\n")
    assert r.message == "after 1 steps the goal (at l2) does not hold"
    r = vp.validate(CORRIDOR, PROBLEM, "(walk l0 l1)\n(run l1 l2)\n")
    assert r.message == "step 2 (run l1 l2) (plan:2): the domain has no action run"
    r = vp.validate(CORRIDOR, PROBLEM, "(walk l0)\n")
    assert r.message == "step 1 (walk l0) (plan:1): walk takes 2 arguments, not 1"
    r = vp.validate(CORRIDOR, PROBLEM, "(walk l0 l9)\n")
    assert r.message == "step 1 (walk l0 l9) (plan:1): there is no object l9"


def test_a_variable_glued_to_its_predicate_is_read_as_two_names():
    # zenotravel's refuel has "(aircraft?a)": FF and Fast Downward read "(aircraft ?a)".
    glued = CORRIDOR.replace("(at ?a) (next ?a ?b)", "(at?a) (next ?a?b)")
    assert glued != CORRIDOR
    assert vp.validate(glued, PROBLEM, "(walk l0 l1)\n(walk l1 l2)\n").valid
    r = vp.validate(glued, PROBLEM, "(walk l1 l2)\n")
    assert r.message == "step 1 (walk l1 l2) (plan:1): precondition (at l1) does not hold"


def test_types_are_checked():
    problem = PROBLEM.replace("(:objects l0 l1 l2 - place)",
                              "(:objects l0 l1 l2 - place rock - object)")
    problem = problem.replace("(next l1 l2)", "(next l1 l2) (next l0 rock)")
    r = vp.validate(CORRIDOR, problem, "(walk l0 rock)\n")
    assert r.message == "step 1 (walk l0 rock) (plan:1): rock is not a place"


def test_deletes_before_adds_and_negative_preconditions():
    # The thesis's side-pp deletes and adds (clear ?fromLoc): the add wins, so the pile's old place
    # stays clear (the one-step plan of blocks-world-task34 relies on it).
    domain, problem = read("thesis/domain.pddl"), read("thesis/blocks-world-task34.pddl")
    r = vp.validate(domain, problem, "(side-pp obj2 posM posB)\n")
    assert r.valid, r.message
    state = vp.reached_state(domain, problem, "(side-pp obj2 posM posB)\n")
    assert ("clear", "posm") in state and ("on", "obj2", "posb") in state
    # move-grip needs (not (clear ?fromLoc)): from a clear position it does not apply.
    r = vp.validate(domain, read("thesis/swap.pddl"), "(move-vacuum obj1 posc posm)\n")
    assert "precondition (on obj1 posc) does not hold" in r.message


def test_unreadable_input_says_where():
    with pytest.raises(vp.InputError, match=r"^domain:1:1: \(define \(domain NAME\)"):
        vp.validate("(define (problem x))", PROBLEM, "")
    with pytest.raises(vp.InputError, match=r"^problem:2:.*'\(' never closed"):
        vp.validate(CORRIDOR, "\n(define (problem c)", "")
    expected = r"^plan:2:1: a step \(action args...\) was expected, got 'walk l1 l2'"
    with pytest.raises(vp.InputError, match=expected):
        vp.validate(CORRIDOR, PROBLEM, "(walk l0 l1)\nwalk l1 l2\n")


def test_command_line_exit_codes(tmp_path):
    d, p, good, bad = (tmp_path / n for n in ("d.pddl", "p.pddl", "good", "bad"))
    d.write_text(CORRIDOR)
    p.write_text(PROBLEM)
    good.write_text("(walk l0 l1)\n(walk l1 l2)\n")
    bad.write_text("(walk l1 l2)\n")
    tool = os.path.join(ROOT, "tools", "validate_plan.py")

    def run(plan):
        return subprocess.run([sys.executable, tool, str(d), str(p), str(plan)],
                              capture_output=True, text=True)
    ok = run(good)
    assert ok.returncode == 0 and ok.stdout.strip() == "valid: 2 steps reach the goal"
    no = run(bad)
    assert no.returncode == 1 and no.stdout.startswith("invalid: step 1 (walk l1 l2)")
    gone = run(tmp_path / "none")
    assert gone.returncode == 2 and "cannot read" in gone.stdout


def planner_binary():
    ws = os.environ.get("IROPRO_WS", os.path.join(ROOT, "ws"))
    path = os.path.join(ws, "devel", "lib", "iropro", "iropro_ff")
    if not os.access(path, os.X_OK):
        pytest.skip("iropro_ff is not built")
    return path


def tasks():
    thesis = os.path.join(DATA, "thesis")
    out = [("thesis/" + p, os.path.join(thesis, "domain.pddl"), os.path.join(thesis, p + ".pddl"))
           for p in ("swap", "house", "blocks-world-task34")]
    for d, p in (("blocks", "probBLOCKS-6-0"), ("gripper", "prob03"),
                 ("logistics00", "probLOGISTICS-4-0"), ("depot", "p01"), ("hanoi", "pfile4"),
                 ("miconic", "s1-0")):
        ipc = os.path.join(DATA, "ipc", d)
        out.append((f"{d}/{p}", os.path.join(ipc, "domain.pddl"), os.path.join(ipc, p + ".pddl")))
    return out


@pytest.mark.parametrize("search", ["ff", "gbfs", "lama", "ehc-lama", "bfws", "lama+bfws",
                                    "ehc-lama+bfws"])
def test_every_search_gives_plans_the_validator_accepts(search, tmp_path):
    ff = planner_binary()
    folder = tmp_path / "tabletop"
    fams = [t for t in tabletop_families.write(str(folder)) if t[2] <= 8]
    jobs = tasks() + [(f"tabletop/{name}", str(folder / "domain.pddl"), path)
                      for _, name, _, path in fams]
    assert len(jobs) >= 20
    for name, domain, problem in jobs:
        plan = tmp_path / "plan"
        r = subprocess.run([ff, "-q", "-o", domain, "-f", problem, "-t", "30", "--search", search,
                            "--plan-file", str(plan)], capture_output=True, text=True)
        assert r.returncode == 0, f"{name}: {r.stdout}"
        with open(domain) as f:
            d = f.read()
        with open(problem) as f:
            p = f.read()
        v = vp.validate(d, p, plan.read_text())
        assert v.valid, f"{name} ({search}): {v.message}"
        plan.unlink()
