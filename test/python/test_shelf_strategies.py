"""The teaching-strategy study (thesis 6.3): step counting, what each strategy guarantees goal by
goal, and the shelf_strategies command (table, --json, --plot, bad arguments)."""
import json
import os
import subprocess
import sys

import pytest

from iropro.shelf import Arrangement, load_config
from iropro.shelf.strategies import Action, Trace, study_from_config

A = Arrangement.of
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "scripts", "shelf_strategies")
NAMES = ["ND", "ND+select", "OD", "OD+select", "D&S", "D&S+select", "NS", "NS+select", "PaS",
         "PaS+select"]


@pytest.fixture(scope="module")
def study():
    return study_from_config(load_config())


@pytest.fixture(scope="module")
def runs(study):
    s, goals = study
    return {st.name: [(s.run(st, g), w) for g, w in goals] for st in s.strategies}


# -- counting -----------------------------------------------------------------------------------
def test_steps_and_select_on_hand_made_ranks():
    t = Trace("X", A([1, 1, 1]), ranks=[9, 6, 3, 2, 1])
    assert t.steps == 4 and t.steps_with_select == 3        # in the top four after 2 actions
    t = Trace("X", A([1, 1, 1]), ranks=[2, 1])
    assert t.steps == 1 and t.steps_with_select == 1        # select costs as much as one more step
    t = Trace("X", A([1, 1, 1]), ranks=[4, 7, 1])
    assert t.steps_with_select == 1                         # select straight from the prior
    assert t.curve(select=True) == [4, 1] and t.curve(select=False) == [4, 7, 1]


def test_correction_is_counted_only_when_it_was_needed():
    acts = [Action("demonstrate"), Action("specify", parameter="stacks", value=3, fallback=True)]
    t = Trace("OD", A([2, 1, 3, 0]), acts, [30, 3, 1])
    assert t.correction_at == 2 and t.corrected(select=False)
    assert t.steps_with_select == 2 and not t.corrected(select=True)   # select after action 1


# -- hand-worked goals ---------------------------------------------------------------------------
def test_most_common_goal(study):
    s, _ = study
    goal = A([2, 1, 1, 0])                 # 49.4 % of the dataset; ranks 2nd under the prior
    by = {st.name: s.run(st, goal) for st in s.strategies}
    assert by["ND"].ranks == [2, 2, 1]     # one object says nothing; two rows touching do
    assert by["NS"].ranks == [2, 1] and by["PaS"].ranks == [2, 1]
    assert all(t.steps_with_select == 1 for t in by.values())


def test_demonstration_cannot_prefer_three_stacks_over_five_or_more(study):
    s, _ = study
    t = s.run(s.strategies[1], A([2, 1, 3, 0]))       # OD
    assert [a.kind for a in t.actions] == ["demonstrate"] * 4 + ["specify"]
    assert t.actions[-1].fallback and t.actions[-1].parameter == "stacks"


def test_prior_aware_specification_skips_the_prior_modes(study):
    s, _ = study
    pas = s.strategies[4]
    assert pas.most_likely == {"rows": 1, "columns": 1, "stacks": 1, "row_gap": 0,
                               "column_gap": 0}
    t = s.run(pas, A([2, 3, 1, 0, 1]))
    assert [(a.parameter, a.value) for a in t.actions] == [("rows", 2), ("columns", 3),
                                                           ("column_gap", 1)]


# -- what the strategies guarantee, goal by goal ---------------------------------------------------
def test_select_never_costs_more(runs):
    for name, rs in runs.items():
        for t, _ in rs:
            assert t.steps_with_select <= t.steps, (name, t.goal)


def test_optimal_demonstration_never_needs_more_than_naive(runs):
    for (od, _), (nd, _) in zip(runs["OD"], runs["ND"]):
        assert od.steps <= nd.steps and od.steps_with_select <= nd.steps_with_select, od.goal


def test_optimal_demonstration_places_at_most_n_plus_m_plus_s_minus_2(runs):
    for t, _ in runs["OD"]:
        demos = sum(1 for a in t.actions if a.kind == "demonstrate")
        g = t.goal
        assert demos <= g.rows + g.columns + g.stacks - 2


def test_specification_strategies_need_at_most_five_steps(runs):
    for name in ("NS", "PaS"):
        for t, _ in runs[name]:
            assert t.steps <= 5 and not t.correction_at, (name, t.goal)
    for (pas, _), (ns, _) in zip(runs["PaS"], runs["NS"]):
        assert pas.steps <= ns.steps, pas.goal


def test_every_session_ends_with_the_goal_first(runs):
    for rs in runs.values():
        assert all(t.ranks[-1] == 1 for t, _ in rs)


# -- the command ---------------------------------------------------------------------------------
def run(*args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True,
                          env=env, timeout=240)


@pytest.fixture(scope="module")
def numbers():
    r = run("--json")
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert list(data) == ["strategies"] and list(data["strategies"]) == NAMES
    return data["strategies"]


def test_json_numbers_keep_the_method_guarantees(numbers):
    for base in ("ND", "OD", "D&S", "NS", "PaS"):
        assert numbers[base + "+select"] <= numbers[base]
    assert numbers["OD"] <= numbers["ND"]
    assert numbers["NS"] <= 5 and numbers["PaS"] <= 5
    assert numbers["PaS"] <= numbers["NS"]


def test_json_numbers_reproduce_the_thesis_findings(numbers):
    # PaS+select is the most efficient (thesis: 1.85 steps; ours: see docs/SHELF.md) ...
    assert min(numbers, key=numbers.get) == "PaS+select"
    assert abs(numbers["PaS+select"] - 1.85) < 0.35
    # ... and the strategies stay within about 1.5 to 3 steps on average
    assert all(1.4 <= v <= 3.1 for v in numbers.values()), numbers
    # the demonstration strategies sit in the thesis's 2-3 band
    for name in ("ND", "OD", "D&S", "ND+select", "OD+select", "D&S+select"):
        assert 2.0 <= numbers[name] <= 3.1, name


def test_table_and_plot(tmp_path):
    png = tmp_path / "strategies.png"
    r = run("--plot", str(png))
    assert r.returncode == 0, r.stderr
    assert "PaS+select" in r.stdout and "mean steps" in r.stdout and "Learning curves" in r.stdout
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000


@pytest.mark.parametrize("args,message", [
    (["--plot", "out.jpg"], "--plot needs a .png file name"),
    (["--rows-fit", "1"], "must be at least 2"),
    (["--config", "/nonexistent.yaml"], "/nonexistent.yaml: cannot read"),
    (["--plot", "/nonexistent-dir/x.png"], "cannot write /nonexistent-dir/x.png"),
])
def test_bad_arguments_are_refused(args, message):
    r = run(*args)
    assert r.returncode == 2 and message in r.stderr, r.stderr
