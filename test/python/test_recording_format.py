"""The recording format (CSV of shared/data/demos): reading with file:line errors, writing the
same format back, and live samples to a recording."""
import glob
import os

import numpy as np
import pytest

from iropro import recording
from iropro.recording import COLUMNS, MALFORMED, TRUNCATED, RecordingError

HERE = os.path.dirname(os.path.abspath(__file__))
DEMOS = sorted(glob.glob(os.path.join(HERE, "..", "data", "demos", "*.csv")))
HEADER = ",".join(COLUMNS) + "\n"


def row(t, left=96.0, right=100.0, q=0.1):
    return ",".join([f"{t}"] + [f"{q}"] * 7 + [f"{left}"] + [f"{q}"] * 7 + [f"{right}"]) + "\n"


def refused(tmp_path, data, name="bad.csv"):
    f = tmp_path / name
    f.write_bytes(data if isinstance(data, bytes) else data.encode())
    with pytest.raises(RecordingError) as e:
        recording.read_csv(str(f))
    return e.value, str(f)


def test_every_study_recording_reads():
    assert len(DEMOS) == 15
    for path in DEMOS:
        rec = recording.read_csv(path)
        assert len(rec) > 2000 and rec.times[0] == 0.0
        assert rec.joints["left"].shape == (len(rec), 7)
        assert rec.line(0) == 2 and rec.line(len(rec) - 1) == len(rec) + 1


@pytest.mark.parametrize("data, kind, line, words", [
    ("", MALFORMED, 1, ["empty"]),
    ("\n\n  \n", MALFORMED, 1, ["empty"]),
    ("time,left_s0\n0,1\n", MALFORMED, 1, ["missing column", "left_s1"]),
    (row(0) + row(0.01), MALFORMED, 1, ["no header line"]),
    (HEADER.replace("left_w0", "left_s0"), MALFORMED, 1, ["left_s0", "column given twice"]),
    (HEADER, MALFORMED, 1, ["fewer than two samples"]),
    (HEADER + row(0) + row(0.01).replace("96.0", "open"), MALFORMED, 3,
     ["left_gripper", "not a number", "'open'"]),
    (HEADER + row(0) + row(0.01).replace("96.0", "nan"), MALFORMED, 3, ["not a finite"]),
    (HEADER + row(0) + row(0.01, left=140), MALFORMED, 3, ["left_gripper", "outside 0 .. 100"]),
    (HEADER + row(0.5) + row(0.2), MALFORMED, 3, ["time", "backwards"]),
    (HEADER + row(0) + row(0.01) + "0.02,0.1,0.1\n" + row(0.03), MALFORMED, 4,
     ["3 values for 17 columns"]),
    (HEADER + row(0) + row(0.01) + row(0.02)[:30], TRUNCATED, 4, ["cut off", "last row"]),
    (HEADER + row(0) + row(0.01) + row(3.0), TRUNCATED, 4, ["2.99 s without a sample",
                                                            "missing"]),
])
def test_bad_files_say_what_and_where(tmp_path, data, kind, line, words):
    e, path = refused(tmp_path, data)
    assert e.kind == kind and e.line == line, str(e)
    assert str(e).startswith(f"{path}:{line}:")
    for w in words:
        assert w in str(e), str(e)


def test_binary_files_are_refused_with_the_line(tmp_path):
    e, _ = refused(tmp_path, (HEADER + row(0)).encode() + b"\x89PNG\x00\x01\n")
    assert e.kind == MALFORMED and e.line == 3 and "binary" in str(e)
    e, _ = refused(tmp_path, (HEADER + row(0) + row(0.01)).encode() + b"\xff\xfe\n")
    assert e.kind == MALFORMED and e.line == 4 and "not UTF-8" in str(e)


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(RecordingError) as e:
        recording.read_csv(str(tmp_path / "none.csv"))
    assert "cannot read" in str(e.value)


def test_write_then_read_gives_the_same_recording(tmp_path):
    rec = recording.read_csv(DEMOS[0])
    out = recording.write_csv(str(tmp_path / "copy.csv"), rec)
    back = recording.read_csv(out)
    assert np.allclose(back.times, rec.times, atol=2e-6)
    for arm in ("left", "right"):
        assert np.allclose(back.joints[arm], rec.joints[arm], atol=1e-10)
        assert np.allclose(back.gripper[arm], rec.gripper[arm])
    assert back.start_time == pytest.approx(rec.start_time, abs=1e-6)
    assert not os.path.exists(out + ".part")


def test_the_header_matches_the_study_files():
    with open(DEMOS[0]) as f:
        assert f.readline() == HEADER


def test_live_samples_become_a_recording():
    log = recording.SampleLog("live")
    assert log.recording() is None
    for k in range(5):
        if k == 2:
            log.set_gripper("left", 12.0)
            log.set_gripper("right", recording.suction_column(True))
        log.add(100.0 + 0.01 * k, {"left": [k] * 7, "right": [-k] * 7})
    log.add(99.0, {"left": [9] * 7, "right": [9] * 7})     # late: dropped
    rec = log.recording()
    assert len(rec) == 5 and rec.start_time == 100.0
    assert rec.times[-1] == pytest.approx(0.04)
    assert list(rec.gripper["left"]) == [100, 100, 12, 12, 12]
    assert list(rec.gripper["right"]) == [100, 100, 0, 0, 0]
    assert rec.joints["right"][3][0] == -3


def test_events_ignore_flicker():
    t = np.arange(0, 3, 0.01)
    col = np.full_like(t, 96.0)
    col[100:200] = 13.0           # held 1 s
    col[250:260] = 13.0           # a 0.1 s flicker
    rec = recording.Recording("x", t, {"left": np.zeros((len(t), 7)),
                                       "right": np.zeros((len(t), 7))},
                              {"left": col, "right": np.full_like(t, 100.0)})
    ev = recording.gripper_events(rec, "left", "claw")
    assert [(e.kind, e.index) for e in ev] == [("grasp", 100), ("release", 200)]
