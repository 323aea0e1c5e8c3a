"""The GUI's entry for learning from a recording: Actions > Learn from a recording lists the
core's recordings grouped by action, a click learns (the core re-enacts it on the table as it
is), the report and the new action are shown, a refusal says why and changes nothing."""
import glob
import os
import shutil

import pytest
from core_helpers import CELL, BaxterTable, baxter_core
from gui_helpers import InProcessCore, click, main_menu

from iropro import recording
from iropro.core import keyframe_extraction as kx
from iropro.gui.controller import GuiController
from iropro.kinematics import ArmKinematics

HERE = os.path.dirname(os.path.abspath(__file__))
DEMOS = sorted(glob.glob(os.path.join(HERE, "..", "data", "demos", "*.csv")))
ROOF = [d for d in DEMOS if "Participant16" in d and "roof" in d][0]
BASE = [d for d in DEMOS if "Participant16" in d and "vacuum" in d][0]


@pytest.fixture(scope="module")
def kin():
    k = {a: ArmKinematics(a) for a in ("left", "right")}
    yield k
    for m in k.values():
        m.close()


def gui_for(tmp_path, kin, boxes):
    folder = tmp_path / "recordings"
    folder.mkdir()
    for p in (ROOF, BASE):
        shutil.copy(p, folder)
    world = BaxterTable(kin, boxes)
    client = InProcessCore(baxter_core(tmp_path / "iropro.db", kin, world, [str(folder)]),
                           world)
    controller = GuiController(client)
    client.attach(controller)
    controller.refresh_names()
    controller.refresh_recordings()
    return controller, client, world


def test_the_menu_lists_the_recordings_by_action(tmp_path, kin):
    controller, _, _ = gui_for(tmp_path, kin, [])
    m = main_menu(controller).find("Actions", "Learn from a recording")
    assert m is not None
    titles = [c.title for c in m.children]
    assert "move-electric-roof (1)" in titles and "move-vacuum-base (1)" in titles
    leaf = m.find("move-electric-roof (1)").children[0]
    assert leaf.title.startswith("Participant16-move-electric-roof-20181212") and \
        leaf.title.endswith("(recordings)")
    assert leaf.command.kind == "learn" and leaf.command.get("path").endswith(".csv")


def test_a_click_learns_the_action_and_shows_the_report(tmp_path, kin):
    ext = kx.KeyframeExtractor(CELL, kin).extract(recording.read_csv(ROOF))
    x, y, _, yaw = ext.object_pose
    controller, client, world = gui_for(tmp_path, kin, [("roof", x, y, yaw)])
    click(controller, "Actions", "Learn from a recording", "move-electric-roof (1)",
          "Participant16")
    st = controller.display.status
    assert st.level in ("ok", "warning"), st.text
    assert st.text.startswith("learned move-electric-roof from Participant16")
    assert "move-electric-roof" in controller.view.action_names
    assert controller.view.action.name == "move-electric-roof"
    assert any(line.startswith("keyframe 1: approach") for line in controller.view.demo_lines)
    assert controller.display.focus == "demonstration"
    assert ("learn_demo", {"path": os.path.join(str(tmp_path / "recordings"),
                                                os.path.basename(ROOF)), "name": ""}) in \
        client.calls


def test_a_refusal_says_why_and_changes_nothing(tmp_path, kin):
    controller, _, _ = gui_for(tmp_path, kin, [("roof", *CELL.positions["posC"], 0.0)])
    click(controller, "Actions", "Learn from a recording", "move-electric-roof (1)",
          "Participant16")
    st = controller.display.status
    assert st.level == "refused" and "put it there" in st.text and "nothing was changed" in st.text
    assert controller.view.action_names == []


def test_no_recordings_says_where_they_come_from(tmp_path, kin):
    controller, _, _ = gui_for(tmp_path, kin, [])
    controller.view.recordings = []
    m = main_menu(controller).find("Actions", "Learn from a recording")
    assert [c.title for c in m.children][0].startswith("(no recordings")
