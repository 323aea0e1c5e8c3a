"""config/shelf.yaml: the shipped file is consistent with the thesis and the work cell, and a
broken one is refused with file:line: field."""
import pytest

from iropro import workcell, yamlio
from iropro.shelf import config as shelf_config

GOOD = open(shelf_config.DEFAULT_PATH).read()


def test_shipped_config_holds_table_6_2():
    cfg = shelf_config.load()
    t = cfg.prior.columns_by_stacks
    assert t[0] == (49.4, 4.4, 0.7, 0.2, 2.3) and t[1] == (29.6, 3.4, 0.4, 0.0, 1.4)
    # the row totals of table 6.2 (57, 35, 6, 2, 0, 0, 0 %) within its rounding
    for line, total in zip(t, (57, 35, 6, 2, 0, 0, 0)):
        assert abs(sum(line) - total) <= 0.5
    assert (cfg.bounds.rows, cfg.bounds.columns, cfg.bounds.stacks) == (2, 7, 5)
    assert cfg.apart_share == pytest.approx(0.0026)


def test_board_lies_on_the_table_left_of_posC_and_clear_of_it():
    cfg = shelf_config.load()
    cell = workcell.load()
    b = cfg.board
    assert b.top == pytest.approx(cell.table.height + b.thickness)
    x0, x1 = b.center[0] - b.size[0] / 2, b.center[0] + b.size[0] / 2
    y0, y1 = b.center[1] - b.size[1] / 2, b.center[1] + b.size[1] / 2
    tx, ty = cell.table.center, cell.table.size
    assert tx[0] - ty[0] / 2 <= x0 and x1 <= tx[0] + ty[0] / 2
    assert tx[1] - ty[1] / 2 <= y0 and y1 <= tx[1] + ty[1] / 2
    pad = cell.pad_size[1] / 2
    for name, (px, py) in cell.positions.items():
        assert py + pad < y0, f"{name} is under the board"
    assert y0 > cell.positions["posC"][1]        # to the robot's left of posC


def broken(old, new):
    text = GOOD.replace(old, new, 1)
    assert text != GOOD, old
    with pytest.raises(yamlio.InputError) as e:
        shelf_config.load_text(text, "shelf.yaml")
    return str(e.value)


def line_of(snippet):
    return GOOD[:GOOD.index(snippet)].count("\n") + 1


def test_missing_table_line():
    msg = broken("    - [0.0, 0.0, 0.0, 0.0, 0.0]     # 7\n", "")
    assert msg.startswith(f"shelf.yaml:{line_of('    - [49.4')}: prior.columns_by_stacks:")
    assert "one line per number of columns" in msg


def test_negative_cell():
    msg = broken("[5.8, 0.5, 0.0, 0.0, 0.0]", "[5.8, -0.5, 0.0, 0.0, 0.0]")
    assert f"shelf.yaml:{line_of('[5.8, 0.5')}: prior.columns_by_stacks[2][1]: must be at " \
           f"least 0.0, got -0.5" == msg


def test_rows_prior_must_add_up_and_keep_both_values():
    assert "prior.rows: must add up to 1, got 0.9" in broken("rows: [0.5, 0.5]", "rows: [0.5, 0.4]")
    assert "both values need a positive probability" in broken("rows: [0.5, 0.5]",
                                                               "rows: [0.0, 1.0]")


def test_example_out_of_the_model():
    msg = broken("- [2, 3, 2, 0, 0]", "- [2, 9, 2, 0, 0]")
    assert f":{line_of('- [2, 3, 2, 0, 0]')}: study.examples[2]: columns (m) must be 1..7" in msg


def test_board_fields():
    assert "board.size[1]: must be positive" in broken("size: [0.38, 0.24]", "size: [0.38, 0]")
    assert "board.use_demonstrated_spacing: must be true or false" in \
        broken("use_demonstrated_spacing: true", "use_demonstrated_spacing: 3")
    assert "board.clearance: missing field" in broken("  clearance: 0.03", "  clearence: 0.03")


def test_unreadable_file():
    with pytest.raises(yamlio.InputError, match="cannot read"):
        shelf_config.load("/nonexistent/shelf.yaml")


def test_params_override_and_are_checked_by_name():
    base = yamlio.load_text(GOOD).data
    cfg = shelf_config.from_mapping(shelf_config.merged(base, {"board": {"clearance": 0.05}}))
    assert cfg.board.clearance == 0.05 and cfg.board.size == (0.38, 0.24)
    with pytest.raises(yamlio.InputError) as e:
        shelf_config.from_mapping(shelf_config.merged(base, {"board": {"size": [0.3]}}))
    assert str(e.value).startswith("shelf ~params: board.size: must be a list of 2 numbers")
