"""The node's message builders and its work queue, without a master."""
import threading

import numpy as np
import pytest

from iropro.sim.camera import Frame, Intrinsics

node = pytest.importorskip("iropro.sim.node")      # needs the generated messages (devel space)


def test_cloud_message_is_organized_xyzrgb_with_packed_colour():
    rgb = np.zeros((2, 3, 3), np.uint8)
    rgb[0, 1] = (200, 10, 30)
    xyz = np.arange(18, dtype=np.float32).reshape(2, 3, 3)
    xyz[1, 2] = np.nan
    msg = node.cloud_message(Frame(0.0, rgb, xyz), "camera_rgb_optical_frame", None)
    assert (msg.height, msg.width, msg.point_step, msg.row_step) == (2, 3, 16, 48)
    assert [(f.name, f.offset) for f in msg.fields] == [("x", 0), ("y", 4), ("z", 8), ("rgb", 12)]
    assert not msg.is_dense
    data = np.frombuffer(msg.data, np.float32).reshape(2, 3, 4)
    assert np.array_equal(data[0, 0, :3], xyz[0, 0]) and np.isnan(data[1, 2, :3]).all()
    packed = data[0, 1, 3:4].view(np.uint32)[0]
    assert ((packed >> 16) & 255, (packed >> 8) & 255, packed & 255) == (200, 10, 30)


def test_camera_info_carries_the_scaled_intrinsics():
    k = Intrinsics(640, 480, 525.0, 525.0, 319.5, 239.5).scaled(320, 240)
    info = node.camera_info_message(k, "camera_rgb_optical_frame", None)
    assert list(info.K) == [262.5, 0.0, 159.5, 0.0, 262.5, 119.5, 0.0, 0.0, 1.0]
    assert info.P[0] == 262.5 and info.P[2] == 159.5 and (info.width, info.height) == (320, 240)


def test_work_queue_runs_calls_in_the_owner_thread_and_survives_failures():
    errors = []
    q = node.SimThread(errors.append)
    owner = {}
    stop = threading.Event()

    def loop():
        owner["id"] = threading.get_ident()
        while not stop.is_set():
            q.drain()
    t = threading.Thread(target=loop)
    t.start()
    try:
        assert q.call(lambda: threading.get_ident()) == owner["id"]
        with pytest.raises(KeyError):
            q.call(lambda: {}["missing"])
        q.post(lambda: 1 / 0)
        assert q.call(lambda: "still running") == "still running"
        assert errors and "ZeroDivisionError" in errors[0]
    finally:
        stop.set()
        t.join()
