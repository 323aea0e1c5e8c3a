"""Bad input everywhere it enters iropro as a file: every reader gets the same corruptions
(missing, a folder, empty, binary, NUL bytes, truncated mid-line, the wrong structure, wrong
columns) and must answer with its documented error naming the file (and, where there is one,
the line or field), never with another exception, a hang or a partial result.

docs/RELIABILITY.md has the table of these cases; this test is what keeps it true.
"""
import os
import subprocess

import pytest
from core_helpers import CELL, ROOT, TableWorld, ff_binary, make_core

from iropro import calibration, workcell, yamlio
from iropro.core import transfer
from iropro.core.errors import CoreError
from iropro.gui import activity
from iropro.scenario.format import load_catalog
from iropro.shelf import config as shelf_config
from iropro.sim import replay, scene

DATA = os.path.join(ROOT, "test", "data")
ELF = b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)) * 4
CALIBRATION_PAIRS = """pairs:
  - {base: [0.5, 0.2, 0.0], camera: [0.1, 0.2, 1.0]}
  - {base: [0.7, 0.2, 0.0], camera: [0.1, 0.0, 1.0]}
  - {base: [0.7, -0.2, 0.0], camera: [-0.3, 0.0, 1.0]}
"""


def _sample(rel):
    with open(os.path.join(ROOT, rel), "rb") as f:
        return f.read()


def _first(folder, ending):
    return os.path.join(folder, sorted(f for f in os.listdir(folder) if f.endswith(ending))[0])


def _bundle(tmp_path):
    core = make_core(tmp_path / "export.db", TableWorld([("base", "posA")]))
    return open(core.export(str(tmp_path / "bundle.json")).files[0], "rb").read()


def _domain_pddl(tmp_path):
    core = make_core(tmp_path / "export.db", TableWorld([("base", "posA")]))
    core.add_action("move", "right")
    return open(core.export(str(tmp_path / "pddl"), "pddl").files[0], "rb").read()


def _import_bundle(path):
    return transfer.import_bundle(path, CELL.vocabulary())


def _import_pddl(path):
    return transfer.import_pddl([path], CELL.vocabulary())


def _scenario(path):
    return load_catalog(CELL, [path])


# reader name -> (how to read a file, the error it raises, a good file's bytes, the file name
# it expects, wrong-structure content)
READERS = {
    "workcell": (workcell.load, yamlio.InputError, lambda t: _sample("config/workcell.yaml"),
                 "workcell.yaml", b"- just\n- a list\n"),
    "shelf config": (shelf_config.load, yamlio.InputError, lambda t: _sample("config/shelf.yaml"),
                     "shelf.yaml", b"board: 3\n"),
    "scene": (lambda p: scene.load_file(p, CELL), yamlio.InputError,
              lambda t: _sample("config/scenes/default.yaml"), "scene.yaml",
              b"objects:\n  - {type: cube, at: [0.6, nan, 0.1]}\n"),
    "scenario": (_scenario, yamlio.InputError,
                 lambda t: _sample("scenarios/72-1-move-base.yaml"), "72-1-move-base.yaml",
                 b"scenario: x\nteach: {not: a list}\n"),
    "activity log": (activity.read_log, yamlio.InputError,
                     lambda t: open(_first(os.path.join(DATA, "activity-logs"), ".log"),
                                    "rb").read(), "p-interop.log",
                     b"2018-12-10,15:31:02,main\n"),
    "recording": (replay.load_demo, yamlio.InputError,
                  lambda t: open(_first(os.path.join(DATA, "demos"), ".csv"), "rb").read(),
                  "p-interop-traj-move-vacuum-base.csv", b"time,left_s0\n0.0,1.0\n"),
    "camera calibration pairs": (calibration.load_pairs, yamlio.InputError,
                                 lambda t: CALIBRATION_PAIRS.encode(), "pairs.yaml",
                                 b"pairs: [{base: [1, 2], camera: oops}]\n"),
    "bundle import": (_import_bundle, (CoreError, yamlio.InputError), _bundle, "bundle.json",
                      b'{"format": "iropro-bundle", "schema_version": 1, "actions": 7}'),
    "PDDL import": (_import_pddl, (CoreError, yamlio.InputError), _domain_pddl, "domain.pddl",
                    b"(define (domain d) (:action a :parameters (?x) :effect (and (p ?x)"),
}


def corruptions(good, wrong):
    cut = len(good) * 3 // 5
    while cut > 1 and good[cut - 1:cut] == b"\n":
        cut -= 1
    return {
        "empty": b"",
        "binary": ELF,
        "NUL bytes": good[:cut] + b"\0\0\0" + good[cut:],
        "truncated": good[:cut],
        "not UTF-8": good[:cut] + b"\xff\xfe" + good[cut:],
        "wrong structure": wrong,
    }


CASES = [(r, c) for r in READERS for c in ("missing", "folder", "empty", "binary", "NUL bytes",
                                           "truncated", "not UTF-8", "wrong structure")]


@pytest.mark.parametrize("reader,case", CASES, ids=[f"{r}-{c}" for r, c in CASES])
def test_a_bad_file_gets_a_clear_error(tmp_path, reader, case):
    read, error, good, name, wrong = READERS[reader]
    path = tmp_path / name
    if case == "folder":
        path.mkdir()
    elif case != "missing":
        path.write_bytes(corruptions(good(tmp_path), wrong)[case])
    try:
        read(str(path))
    except error as exc:
        message = str(exc)
        assert str(path) in message, message
        assert message.split(str(path), 1)[1].strip(" :"), f"says nothing more: {message}"
        if isinstance(exc, yamlio.InputError) and case in ("NUL bytes", "not UTF-8"):
            assert exc.line is not None and exc.line >= 1, message
        return
    # Only a file cut at a harmless place may still be a (shorter) good file, and an empty
    # scene file is by design an empty table.
    assert case == "truncated" or (reader, case) == ("scene", "empty"), \
        f"{reader}: {case} was accepted"


@pytest.mark.parametrize("reader", sorted(READERS))
def test_the_good_file_reads(tmp_path, reader):
    """The corruptions start from a file the reader accepts (else the cases prove nothing)."""
    read, _, good, name, _ = READERS[reader]
    path = tmp_path / name
    path.write_bytes(good(tmp_path))
    assert read(str(path)) is not None


def test_an_oversized_file_is_refused_without_reading_it_all(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "wb") as f:
        f.truncate(yamlio.MAX_TEXT_BYTES + 10)       # sparse: no disk used
    with pytest.raises(yamlio.InputError, match="larger than 64 MB"):
        workcell.load(str(path))


def test_yaml_nested_too_deeply(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text("a: " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(yamlio.InputError, match="deep.yaml"):
        workcell.load(str(path))


PLANNER = ff_binary()


@pytest.mark.skipif(PLANNER is None, reason="iropro_ff is not built")
@pytest.mark.parametrize("case", ["missing", "empty", "binary", "truncated", "wrong structure",
                                  "deep nesting"])
def test_the_planner_reports_bad_pddl_with_file_and_line(tmp_path, case):
    good = _sample("test/data/ipc/blocks/domain.pddl")
    problem = os.path.join(ROOT, "test/data/ipc/blocks/probBLOCKS-4-0.pddl")
    path = tmp_path / "domain.pddl"
    content = dict(corruptions(good, b"(define (problem p) (:domain d))"),
                   **{"deep nesting": b"(define (domain d) " + b"(" * 100000 + b")" * 100000})
    if case != "missing":
        path.write_bytes(content[case])
    run = subprocess.run([PLANNER, "-o", str(path), "-f", problem, "-t", "10", "-q"],
                         capture_output=True, timeout=60)
    out = (run.stdout + run.stderr).decode("utf-8", "replace")
    assert run.returncode not in (0, 2, 3) and run.returncode > 0, (run.returncode, out)
    assert str(path) in out, out
    if case in ("truncated", "wrong structure"):
        assert f"{path}:" in out and "error" in out, out
