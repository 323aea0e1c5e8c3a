"""replay_activity_log: every event of every study log maps to an interaction of this GUI."""
import glob
import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT
from core_helpers import CELL

from iropro import yamlio
from iropro.gui import activity

LOGS = sorted(glob.glob(os.path.join(ROOT, "test", "data", "activity-logs", "*.log")))
SCRIPT = os.path.join(ROOT, "scripts", "replay_activity_log")
MAPPER = activity.ActivityMapper(CELL)


def test_the_eleven_logs_are_here():
    assert len(LOGS) == 11


@pytest.mark.parametrize("path", LOGS, ids=os.path.basename)
def test_every_event_of_a_study_log_is_supported(path):
    """The command as the issue states it (replay_activity_log FILE --json), on each log."""
    out = subprocess.run([sys.executable, SCRIPT, path, "--json"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    summary = json.loads(out.stdout.strip())
    assert summary["unsupported"] == []
    _, rows = activity.summarize(activity.read_log(path), MAPPER)
    assert summary["events"] == summary["supported"] == len(rows) > 200


def test_events_map_to_the_entry_with_their_details():
    log = "\n".join([
        "2018-12-06,17:00:44,home,0,create user User6",
        "d,t,s,2.3.2,add precondition:posM clear",
        "d,t,s,2.3.1,delete effect:posB clear",
        "d,t,s,2.1.2,change type to: element",
        "d,t,s,4.2.1,add goal state:obj2 on",
        "d,t,s,4.3.0.1,plan found with number of steps: 3",
        "d,t,s,2.0.5,switch to: perception"])
    rows = [MAPPER.interaction(e) for e in activity.parse_log(log)]
    assert all(rows)
    user, pre, eff, typ, goal, plan, view = rows
    assert "user:=User6" in user.how
    assert pre.how == ("menu: Actions > Conditions > Add precondition > … is clear > "
                       "posM is clear") and pre.service == "add_condition"
    assert eff.how.endswith("Effects (then) > posB is clear > remove")
    assert typ.service == "change_type" and typ.how.endswith("> element")
    assert goal.service == "add_goal" and "obj2 is on" in goal.how
    assert "plan found, 3 steps" in plan.how
    assert view.how == "menu: View > [ ] perception"


def test_what_this_gui_cannot_do_is_reported_unsupported():
    log = "\n".join(["d,t,s,9.9,teleport the robot",
                     "d,t,s,2.3.2,add precondition:obj1 glued",
                     "d,t,s,2.0.5,switch to: kitchen",
                     "d,t,s,4.2.1,add goal state:obj9 on",
                     "d,t,s,2.2.2,stop demo"])
    summary, _ = activity.summarize(activity.parse_log(log), MAPPER)
    assert summary == {"events": 5, "supported": 1, "unsupported": [
        "9.9", "2.3.2 (add precondition:obj1 glued)", "2.0.5 (switch to: kitchen)",
        "4.2.1 (add goal state:obj9 on)"]}


def test_a_malformed_line_is_an_error_with_its_line():
    with pytest.raises(yamlio.InputError) as err:
        activity.parse_log("d,t,s,1.1,add new action: action1\nd,t,broken\n", "x.log")
    assert str(err.value).startswith("x.log:2: expected 'date,time,screen,code,text'")
    with pytest.raises(yamlio.InputError, match="x.log:1: code: not an event code"):
        activity.parse_log("d,t,s,abc,hello", "x.log")
    with pytest.raises(yamlio.InputError, match="cannot read"):
        activity.read_log("/nonexistent/file.log")


def test_the_command_prints_one_json_line(tmp_path):
    out = subprocess.run([sys.executable, SCRIPT, LOGS[0], "--json"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout.strip())
    assert set(data) == {"events", "supported", "unsupported"} and data["unsupported"] == []
    bad = tmp_path / "bad.log"
    bad.write_text("d,t,s,9.9,teleport\n")
    out = subprocess.run([sys.executable, SCRIPT, str(bad), "--json"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 1 and json.loads(out.stdout)["unsupported"] == ["9.9"]
    bad.write_text("nonsense\n")
    out = subprocess.run([sys.executable, SCRIPT, str(bad)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 2 and "bad.log:1:" in out.stderr
