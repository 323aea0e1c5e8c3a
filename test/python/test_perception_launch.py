"""launch/perception.launch writes every tabletop_segmentation setting, with the work cell's
values from config/workcell.yaml where the cell defines them, and the recorded-cloud settings
files only name settings that exist. A setting added to the C++ pipeline but forgotten here, or
a workcell value changed in one place only, fails this test."""
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET

import pytest

from iropro import yamlio

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
LAUNCH = os.path.join(ROOT, "launch", "perception.launch")
NODE_PARAMS = {"target_frame", "tf_timeout", "wait_timeout", "fresh_cloud", "continuous",
               "continuous_period"}


def segment_pcd():
    for candidate in (os.path.join(os.environ.get("IROPRO_WS", os.path.join(ROOT, "ws")),
                                   "devel", "lib", "iropro", "segment_pcd"),
                      shutil.which("segment_pcd")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    pytest.skip("segment_pcd is not built")


def pipeline_defaults():
    out = subprocess.run([segment_pcd(), "--list-params"], capture_output=True, text=True,
                         check=True).stdout
    defaults = {}
    for line in out.splitlines():
        name, _, rest = line.partition("=")
        defaults[name.strip()] = rest.split("#")[0].strip()
    return defaults


def launch_params():
    node = ET.parse(LAUNCH).getroot().find("node")
    assert node.get("name") == "tabletop_segmentation"
    assert node.get("type") == "tabletop_segmentation"
    return {p.get("name"): p.get("value") for p in node.findall("param")}


def same(a, b):
    try:
        return float(a) == float(b)
    except ValueError:
        return a == b


def test_every_pipeline_setting_is_written_with_its_default():
    defaults = pipeline_defaults()
    written = launch_params()
    assert set(written) - NODE_PARAMS == set(defaults)
    for name, value in defaults.items():
        assert same(written[name], value), f"{name}: launch {written[name]}, code {value}"


def test_workcell_values_are_the_launch_defaults():
    perception = yamlio.load_file(os.path.join(ROOT, "config", "workcell.yaml")).data["perception"]
    written = launch_params()
    crop = perception["crop_box"]
    for axis in "xyz":
        assert float(written[f"crop_{axis}_min"]) == crop[axis][0]
        assert float(written[f"crop_{axis}_max"]) == crop[axis][1]
    for name in ("plane_max_angle_deg", "table_min_points", "plane_inlier_distance",
                 "object_min_height", "cluster_tolerance", "cluster_min_points",
                 "cluster_max_points"):
        assert float(written[name]) == perception[name], name
    assert written["target_frame"] == "base"


@pytest.mark.parametrize("name", ["perception_mosd.yaml", "perception_sparse_zup.yaml"])
def test_settings_files_name_known_settings(name):
    defaults = pipeline_defaults()
    data = yamlio.load_file(os.path.join(ROOT, "config", name)).data
    assert set(data) <= set(defaults), set(data) - set(defaults)
