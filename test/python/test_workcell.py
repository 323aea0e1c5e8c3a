import pytest

from iropro import workcell, yamlio
from iropro.workcell import DEFAULT_PATH


@pytest.fixture(scope="module")
def text():
    with open(DEFAULT_PATH) as f:
        return f.read()


def test_the_thesis_cell_loads(text):
    cell = workcell.load()
    assert cell.frame == "base"
    assert cell.positions["posA"] == (0.656, -0.33) and cell.positions["posB"] == (0.76, -0.01)
    assert cell.object_types["base"].size == (0.04, 0.11, 0.04)
    assert cell.object_types["roof"].properties == ("thin",)
    assert cell.arms["left"].gripper == "claw" and cell.arms["right"].gripper == "suction"
    assert cell.perception["on_position_threshold"] == 0.07
    lms = {lm.name: lm for lm in cell.position_landmarks()}
    assert lms["posC"].position[:2] == (0.656, 0.25)
    assert abs(lms["posC"].position[2] - (cell.table.height + 0.0025)) < 1e-9
    assert cell.may_stack("roof", "cube") and not cell.may_stack("cube", "roof")
    assert cell.may_stack("base", "position") and not cell.may_stack("base", "base")


def _broken(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


@pytest.mark.parametrize("old,new,where", [
    # a missing field is named, at the line of its parent
    ("  height: -0.18\n", "", "table.height: missing field"),
    ("  roof: object\n", "  roof: building\n", "types.roof: unknown parent type 'building'"),
    ("    size: [0.04, 0.11, 0.04]", "    size: [0.04, -0.11, 0.04]",
     "object_types.base.size[1]: must be positive, got -0.11"),
    ("    properties: [thin]", "    properties: [pointy]",
     "object_types.roof.properties[0]: 'pointy' is not a one-argument predicate"),
    ("  cube: [position, base]", "  cube: [position, pillar]",
     "stacking.cube[1]: unknown type 'pillar'"),
    ('    english: "{0} is on {1}"', '    english: "{0} is on it"',
     "predicates.on.english: template must mention {1}"),
    ("{x: [0.0, 1.0]", "{x: [1.0, 0.0]", "perception.crop_box.x: lower bound"),
    ("    gripper: claw ", "    gripper: hook ", "arms.left.gripper: must be claw or suction"),
    ("  posA: [0.656, -0.33]", "  posA: [0.656]", "positions.posA: must be a list of 2 numbers"),
])
def test_broken_files_are_refused_with_the_field_and_line(text, old, new, where):
    bad = _broken(text, old, new)
    with pytest.raises(yamlio.InputError) as info:
        workcell.load_text(bad, "cell.yaml")
    msg = str(info.value)
    assert where in msg
    # the line named is the line of the field (or of its parent when the field is missing)
    line = int(msg.split(":")[1])
    lines = bad.splitlines()
    field = where.split(":")[0].split(".")[-1].split("[")[0]
    assert field in lines[line - 1] or where.endswith("missing field")


def test_missing_file_and_yaml_syntax_errors_are_reported(tmp_path):
    with pytest.raises(yamlio.InputError, match="cannot read"):
        workcell.load(str(tmp_path / "nope.yaml"))
    p = tmp_path / "bad.yaml"
    p.write_text("frame: base\ntable: [1, 2\n")
    with pytest.raises(yamlio.InputError, match=r"bad.yaml:\d+: YAML syntax error"):
        workcell.load(str(p))


def test_environment_variable_selects_the_file(tmp_path, monkeypatch, text):
    p = tmp_path / "cell.yaml"
    p.write_text(text.replace("posB: [0.76, -0.01]", "posB: [0.8, 0.1]"))
    monkeypatch.setenv("IROPRO_WORKCELL", str(p))
    assert workcell.load().positions["posB"] == (0.8, 0.1)
