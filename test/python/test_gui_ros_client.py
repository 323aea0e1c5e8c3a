"""The ROS client's conversions (no master needed): replies and latched messages to plain
Python, and the service table the GUI calls."""
from iropro import msg as M
from iropro import srv as S
from iropro.gui import ros_client
from iropro.gui.menu import all_commands, main_menu
from iropro.gui.view import CoreView, Display


def test_plan_and_shelf_messages_become_views():
    m = M.PlanResult(problem="swap", outcome="plan found", message="3 steps",
                     steps=[M.PlanStep(action="move", args=["obj1", "posA", "posC"],
                                       text="move obj1 from posA to posC")],
                     hints=["h"], hint_kinds=["planner"], seconds=0.5)
    v = ros_client.plan_view(m)
    assert v.executable and v.steps[0].args == ("obj1", "posA", "posC")
    assert v.steps[0].text == "move obj1 from posA to posC" and v.hint_kinds == ["planner"]
    unset = M.ShelfArrangement.UNSET
    p = M.ShelfProposals(status=M.ShelfProposals.CONFLICT, message="no",
                         specified=M.ShelfArrangement(rows=unset, columns=3, stacks=unset,
                                                      row_gap=unset, column_gap=0),
                         proposals=[M.ShelfArrangement(rank=1, text="1 x 3", probability=0.5)],
                         has_selection=True, selected=M.ShelfArrangement(rank=1))
    s = ros_client.shelf_view(p)
    assert s.status == "conflict" and s.specified == {"columns": 3, "column_gap": 0}
    assert s.selected_rank == 1 and s.proposals[0].text == "1 x 3"


def test_replies_keep_only_what_they_carry():
    c = ros_client.RosCoreClient.__new__(ros_client.RosCoreClient)
    res = S.ActionCommandResponse(success=False, message="no action named 'x'")
    r = c._reply("open_action", res)
    assert not r.success and r.action is None and r.state is None and r.plan is None
    res = S.SolveResponse(success=True, message="m",
                          result=M.PlanResult(problem="p", outcome="no plan"))
    r = c._reply("solve", res)
    assert r.plan.outcome == "no plan" and r.plan.problem == "p"


def test_every_core_service_the_menus_use_has_a_type():
    types = ros_client.service_types("/iropro_core")
    assert types["add_condition"] == ("/iropro_core/add_condition", S.ModelEdit)
    assert types["stop"][0] == "/iropro_core/stop"
    from core_helpers import CELL
    from test_gui_menu import swap_problem, thesis_move
    from iropro.gui.view import ShelfProposal, ShelfView
    shelf = ShelfView("ok", "", [ShelfProposal(1, "1 x 3", 0.5)], 1, False, {"stacks": 2})
    root = main_menu(CoreView(action=thesis_move(), action_names=["move"],
                              problem=swap_problem(), problem_names=["swap"], shelf=shelf),
                     Display(), CELL.vocabulary(), CELL)
    kinds = {c.kind for c in all_commands(root)}
    assert {"core", "shelf", "solve", "execute", "view", "refresh", "stop"} <= kinds
    for cmd in all_commands(root):
        if cmd.kind == "core":
            name, srv_type = types[cmd.service]
            srv_type._request_class(**cmd.request())       # the fields exist and type-check
        if cmd.kind == "shelf":
            ros_client.SHELF_TYPES[cmd.service]._request_class(**cmd.request())


def test_bad_position_params_are_refused_by_name():
    import pytest
    from iropro.gui.node import ParamError, vector_param
    assert vector_param("menu_position", None, value=[0.6, -1.5, "0.3"]) == (0.6, -1.5, 0.3)
    for bad in ([0.6, -1.5], "left", [0.1, float("nan"), 0.2], None):
        with pytest.raises(ParamError, match=r"~menu_position must be 3 numbers"):
            vector_param("menu_position", None, value=bad if bad is not None else 5)
