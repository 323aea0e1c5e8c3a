"""Camera calibration from point pairs (iropro.calibration, scripts/calibrate_camera)."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from iropro import calibration, package_path, yamlio
from iropro.kinematics import rotation_matrix

# the work cell's Kinect mount (config/camera_calibration.launch), as the truth
XYZ = (0.189, 0.04, 0.775)
QUAT = (-0.00337, 0.42415, -0.00337, 0.90558)


def pairs(n=8, noise=0.0, seed=3):
    rng = np.random.default_rng(seed)
    R = rotation_matrix(np.array(QUAT) / np.linalg.norm(QUAT))
    base = np.column_stack([rng.uniform(0.5, 0.9, n), rng.uniform(-0.4, 0.4, n),
                            rng.uniform(-0.2, 0.1, n)])
    cam = (base - np.array(XYZ)) @ R            # camera = R^T (base - t)
    return base, cam + rng.normal(0.0, noise, cam.shape)


def angle(q1, q2):
    return 2 * math.acos(min(1.0, abs(float(np.dot(q1, q2)))))


def test_exact_pairs_give_the_mount_back():
    base, cam = pairs()
    cal = calibration.fit(base, cam)
    assert np.allclose(cal.translation, XYZ, atol=1e-6)
    assert angle(cal.rotation, np.array(QUAT) / np.linalg.norm(QUAT)) < 1e-6
    assert cal.rms < 1e-9


def test_noisy_clicks_stay_within_millimetres_and_residuals_show_the_noise():
    base, cam = pairs(n=12, noise=0.003)
    cal = calibration.fit(base, cam)
    assert np.linalg.norm(np.subtract(cal.translation, XYZ)) < 0.006
    assert math.degrees(angle(cal.rotation, np.array(QUAT) / np.linalg.norm(QUAT))) < 1.0
    assert 0.001 < cal.rms < 0.008


@pytest.mark.parametrize("base, cam, says", [
    ([[0, 0, 0], [1, 0, 0]], [[0, 0, 0], [1, 0, 0]], "at least 3"),
    ([[0, 0, 0], [0.5, 0, 0], [1, 0, 0]], [[0, 0, 0], [0.5, 0, 0], [1, 0, 0]], "on a line"),
    ([[0, 0, 0], [1, 0, 0], [0, float("nan"), 0]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
     "not finite"),
    ([[0, 0]], [[0, 0]], "3-D"),
])
def test_pairs_that_determine_nothing_are_refused(base, cam, says):
    with pytest.raises(calibration.CalibrationError, match=says):
        calibration.fit(base, cam)


def test_the_launch_file_round_trips_and_the_shipped_one_reads():
    cal = calibration.fit(*pairs())
    xyz, quat, parent, child = calibration.read_launch(calibration.launch_text(cal))
    assert np.allclose(xyz, XYZ, atol=1e-5) and np.allclose(quat, QUAT, atol=1e-4)
    assert (parent, child) == ("base", "camera_link")
    with open(package_path("config", "camera_calibration.launch")) as f:
        xyz, quat, parent, child = calibration.read_launch(f.read(), "camera_calibration")
    assert (parent, child) == ("base", "camera_link") and np.allclose(xyz, XYZ)
    for bad, says in (('<node args="1 2 3"/>', "must be x y z"),
                      ('<node/>', "no static_transform_publisher"),
                      ('<node args="1 2 3 0 0 0 2 base camera_link"/>', "unit quaternion")):
        with pytest.raises(yamlio.InputError, match=says):
            calibration.read_launch(bad)


def test_the_tool_reads_a_pairs_file_and_writes_the_calibration(tmp_path):
    base, cam = pairs()
    src = tmp_path / "pairs.yaml"
    src.write_text("pairs:\n" + "".join(f"  - {{base: {list(b)}, camera: {list(c)}}}\n"
                                        for b, c in zip(base, cam)))
    out = tmp_path / "calibration.launch"
    script = package_path("scripts", "calibrate_camera")
    r = subprocess.run([sys.executable, script, "--pairs-file", str(src), "--out", str(out)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "RMS 0.0 mm" in r.stdout
    xyz, _, _, _ = calibration.read_launch(out.read_text())
    assert np.allclose(xyz, XYZ, atol=1e-4)
    src.write_text("pairs:\n  - {base: [0, 0], camera: [1, 2, 3]}\n")
    r = subprocess.run([sys.executable, script, "--pairs-file", str(src), "--out", str(out)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "pairs.yaml:2: pairs[0]: points have three" in r.stderr
    assert os.path.exists(out)
