"""The simulated Kinect: organized, metric clouds (optical frame), colours perception can use."""
import numpy as np
import pytest

from iropro.sim.camera import FAR, NEAR, Kinect

from sim_helpers import CELL, TABLE, load, make_sim

SCENE = """objects:
  - {name: cube, type: cube, at: posM}
  - {name: base, type: base, at: posA}
  - {name: roof, type: roof, at: posC}
  - {name: c2, type: cube, at: posB}
  - {name: c3, type: cube, on: c2}"""


@pytest.fixture(scope="module")
def sim():
    s = make_sim(camera=True, camera_width=320, camera_height=240)
    load(s, SCENE)
    yield s
    s.close()


@pytest.fixture(scope="module")
def frame(sim):
    return sim.capture()


def in_box(points, centre, half, zlo, zhi):
    return ((np.abs(points[..., 0] - centre[0]) < half[0])
            & (np.abs(points[..., 1] - centre[1]) < half[1])
            & (points[..., 2] > zlo) & (points[..., 2] < zhi))


def test_cloud_is_organized_with_nans_where_nothing_is_seen(frame):
    assert frame.xyz.shape == (240, 320, 3) and frame.xyz.dtype == np.float32
    assert frame.rgb.shape == (240, 320, 3) and frame.rgb.dtype == np.uint8
    z = frame.depth
    finite = np.isfinite(z)
    assert finite.sum() > 0.8 * z.size
    assert np.all((z[finite] >= NEAR * 0.999) & (z[finite] <= FAR))
    assert np.all(np.isnan(frame.xyz[~finite]))


def test_intrinsics_scale_with_the_resolution(sim):
    k = sim.camera.intrinsics
    assert (k.width, k.height, k.fx, k.fy, k.cx, k.cy) == (320, 240, 262.5, 262.5, 159.5, 119.5)
    with pytest.raises(ValueError, match="aspect"):
        Kinect(sim.world.p, CELL.camera, 320, 200)


def test_table_is_a_metric_plane_with_enough_points(sim, frame):
    pts = sim.camera.to_base(frame.xyz)
    t = CELL.table
    table = in_box(pts, t.center, (t.size[0] / 2, t.size[1] / 2), TABLE - 0.005, TABLE + 0.005)
    assert table.sum() >= 5000                      # perception's table_min_points
    assert np.median(pts[table][:, 2]) == pytest.approx(TABLE, abs=0.002)


def test_a_cubes_top_face_is_at_its_height_in_base(sim, frame):
    pts = sim.camera.to_base(frame.xyz)
    x, y = CELL.positions["posM"]
    top = in_box(pts, (x, y), (0.025, 0.025), TABLE + 0.03, TABLE + 0.08)
    assert top.sum() > 100
    assert np.median(pts[top][:, 2]) == pytest.approx(TABLE + 0.05, abs=0.003)
    # the stack of two on posB: its top at 10 cm
    x, y = CELL.positions["posB"]
    stack = in_box(pts, (x, y), (0.025, 0.025), TABLE + 0.08, TABLE + 0.13)
    assert np.median(pts[stack][:, 2]) == pytest.approx(TABLE + 0.10, abs=0.003)


def test_objects_and_table_have_distinct_colours(sim, frame):
    pts = sim.camera.to_base(frame.xyz)
    t = CELL.table
    table = in_box(pts, t.center, (t.size[0] / 2, t.size[1] / 2), TABLE - 0.003, TABLE + 0.003)
    means = {"table": frame.rgb[table].mean(axis=0)}
    for name, pos in (("cube", "posM"), ("base", "posA"), ("roof", "posC")):
        x, y = CELL.positions[pos]
        sel = in_box(pts, (x, y), (0.015, 0.015), TABLE + 0.025, TABLE + 0.06)
        assert sel.sum() > 30, name
        means[name] = frame.rgb[sel].mean(axis=0)
    assert np.argmax(means["cube"]) == 0 and np.argmax(means["base"]) == 2
    assert np.argmax(means["roof"]) == 1
    names = list(means)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert np.linalg.norm(means[a] - means[b]) > 60, (a, b)


def test_projection_agrees_with_the_cloud(sim, frame):
    x, y = CELL.positions["posM"]
    u, v = sim.camera.project((x, y, TABLE + 0.05))
    p = sim.camera.to_base(frame.xyz[int(round(v)), int(round(u))])
    assert np.linalg.norm(p - (x, y, TABLE + 0.05)) < 0.01


def test_cpu_renderer_and_640x480_give_the_same_geometry(sim, frame):
    tiny = Kinect(sim.world.p, CELL.camera, 320, 240, hardware_gl=False)
    _, z = tiny.render()
    both = np.isfinite(z) & np.isfinite(frame.depth)
    assert both.sum() > 0.8 * z.size
    assert np.median(np.abs(z[both] - frame.depth[both])) < 0.001
    big = Kinect(sim.world.p, CELL.camera, 640, 480, hardware_gl=sim.world.renderer != "tiny")
    assert big.intrinsics.fx == 525.0 and big.intrinsics.cx == 319.5
    f2 = big.capture()
    assert f2.xyz.shape == (480, 640, 3)
    # the same table point seen at both resolutions
    pts = big.to_base(f2.xyz)
    t = CELL.table
    table = in_box(pts, t.center, (t.size[0] / 2, t.size[1] / 2), TABLE - 0.005, TABLE + 0.005)
    assert table.sum() >= 4 * 5000
