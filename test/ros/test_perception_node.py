#!/usr/bin/env python3
"""tabletop_segmentation over ROS: ray-cast clouds of the work cell in the Kinect's optical
frame go in on the cloud topic; ~segment answers with the table and the objects in base, the
latched ~result and ~markers follow; bad input (no cloud, empty, all NaN, unknown frame, no
plane, a bare table, a malformed message) gets a status that says what went wrong, and the node
keeps answering."""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import PointCloud2, PointField
from tf.transformations import quaternion_from_matrix
from visualization_msgs.msg import MarkerArray

from iropro.msg import SegmentationResult
from iropro.srv import Segment

SERVICE = "/tabletop_segmentation/segment"
CLOUD_TOPIC = "/test_cloud"
OPTICAL = "camera_rgb_optical_frame"
TABLE_Z = -0.18
# (centre x, y, size x, y, z, yaw, rgb): a cube, a base and a roof of config/workcell.yaml on
# positions posA, posC and posB, standing on the table.
CELL = [((0.656, -0.33), (0.066, 0.066, 0.05), 0.3, (217, 51, 51)),
        ((0.656, 0.25), (0.04, 0.11, 0.04), -0.2, (51, 102, 217)),
        ((0.76, -0.01), (0.04, 0.067, 0.05), 0.6, (51, 179, 77))]
# what perception makes of them with the work cell's object models: a cube, a base, and a box
# of a roof's footprint that has a flat top where a roof has a ridge (no type, with the reason)
CELL_TYPES = ["cube", "base", "unknown"]


def rpy_matrix(yaw, pitch, roll):
    cy, sy, cp, sp, cr, sr = (np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch),
                              np.cos(roll), np.sin(roll))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def render(boxes, table=True, width=640, height=480):
    """Points (optical frame, NaN where nothing is hit) and colours of the scene, as the torso
    Kinect of the work cell sees it (base -> camera_link as in config/workcell.yaml)."""
    f = 525.0 * width / 640.0
    cx, cy = (width - 1) / 2.0, (height - 1) / 2.0
    optical_to_link = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float)
    rot = rpy_matrix(-0.014, 0.876, -0.014) @ optical_to_link
    origin = np.array([0.189, 0.04, 0.775])
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    ray = np.stack([(u - cx) / f, (v - cy) / f, np.ones_like(u, dtype=float)], axis=-1)
    d = ray @ rot.T
    best = np.full(u.shape, np.inf)
    rgb = np.zeros(u.shape + (3,), dtype=np.uint8)
    if table:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (TABLE_Z - origin[2]) / d[..., 2]
        p = origin + t[..., None] * d
        hit = (t > 0) & (p[..., 0] >= 0.42) & (p[..., 0] <= 1.02) & (np.abs(p[..., 1]) <= 0.6)
        best[hit] = t[hit]
        rgb[hit] = (150, 120, 90)
    for (bx, by), size, yaw, colour in boxes:
        centre = np.array([bx, by, TABLE_Z + size[2] / 2.0])
        c, s = np.cos(-yaw), np.sin(-yaw)
        to_box = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        ob = to_box @ (origin - centre)
        db = d @ to_box.T
        t0 = np.zeros(u.shape)
        t1 = np.full(u.shape, np.inf)
        with np.errstate(divide="ignore", invalid="ignore"):
            for a in range(3):
                half = size[a] / 2.0
                ta = (-half - ob[a]) / db[..., a]
                tb = (half - ob[a]) / db[..., a]
                t0 = np.maximum(t0, np.minimum(ta, tb))
                t1 = np.minimum(t1, np.maximum(ta, tb))
        hit = (t0 <= t1) & (t0 > 0) & (t0 < best)
        best[hit] = t0[hit]
        rgb[hit] = colour
    points = ray * best[..., None]
    points[~np.isfinite(best)] = np.nan
    return points.astype(np.float32), rgb


def camera_transforms():
    """base -> camera_link (config/workcell.yaml) and camera_link -> the optical frame."""
    out = []
    for parent, child, xyz, rot in [
            ("base", "camera_link", (0.189, 0.04, 0.775), rpy_matrix(-0.014, 0.876, -0.014)),
            ("camera_link", OPTICAL, (0, 0, 0),
             np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], dtype=float))]:
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id = parent
        t.child_frame_id = child
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
        m = np.eye(4)
        m[:3, :3] = rot
        q = quaternion_from_matrix(m)
        r = t.transform.rotation
        r.x, r.y, r.z, r.w = q
        out.append(t)
    return out


def make_cloud(points, rgb, frame=OPTICAL):
    height, width = points.shape[:2]
    packed = ((rgb[..., 0].astype(np.uint32) << 16) | (rgb[..., 1].astype(np.uint32) << 8)
              | rgb[..., 2].astype(np.uint32))
    data = np.zeros((height, width), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"),
                                            ("rgb", "<u4")])
    data["x"], data["y"], data["z"] = points[..., 0], points[..., 1], points[..., 2]
    data["rgb"] = packed
    msg = PointCloud2()
    msg.header.frame_id = frame
    msg.height, msg.width = height, width
    msg.fields = [PointField("x", 0, PointField.FLOAT32, 1),
                  PointField("y", 4, PointField.FLOAT32, 1),
                  PointField("z", 8, PointField.FLOAT32, 1),
                  PointField("rgb", 12, PointField.FLOAT32, 1)]
    msg.is_bigendian = False
    msg.point_step = 16
    msg.row_step = 16 * width
    msg.is_dense = False
    msg.data = data.tobytes()
    return msg


class PerceptionNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_perception_node")
        cls.tf = tf2_ros.StaticTransformBroadcaster()
        cls.tf.sendTransform(camera_transforms())
        cls.pub = rospy.Publisher(CLOUD_TOPIC, PointCloud2, queue_size=1)
        cls.current = None
        cls.lock = threading.Lock()
        cls.stop = False
        cls.thread = threading.Thread(target=cls.publish_loop, daemon=True)
        rospy.wait_for_service(SERVICE, timeout=60)
        cls.segment = rospy.ServiceProxy(SERVICE, Segment)
        cls.thread.start()

    @classmethod
    def tearDownClass(cls):
        cls.stop = True

    @classmethod
    def publish_loop(cls):
        while not cls.stop and not rospy.is_shutdown():
            with cls.lock:
                msg = cls.current
            if msg is not None:
                msg.header.stamp = rospy.Time.now()
                cls.pub.publish(msg)
            time.sleep(0.1)

    def feed(self, msg):
        with self.lock:
            type(self).current = msg

    def call(self, timeout=5.0):
        started = time.time()
        result = self.segment(timeout=timeout).result
        return result, time.time() - started

    def test_0_no_cloud_yet(self):
        # Nothing has been published: the call waits its timeout and says so.
        result, took = self.call(timeout=0.5)
        self.assertEqual(result.status, SegmentationResult.NO_CLOUD, result.message)
        self.assertIn("cloud", result.message)
        self.assertLess(took, 5.0)

    def test_1_cell_objects(self):
        self.feed(make_cloud(*render(CELL)))
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.OK, result.message)
        self.assertEqual(result.header.frame_id, "base")
        self.assertAlmostEqual(result.table.pose.pose.position.z, TABLE_Z, delta=0.005)
        self.assertEqual(len(result.objects), 3, result.message)
        self.assertEqual([o.name for o in result.objects], ["obj1", "obj2", "obj3"])
        self.assertEqual(list(result.supported_by), [-1, -1, -1])
        for ((bx, by), size, _, _), want_type in zip(CELL, CELL_TYPES):
            near = [o for o in result.objects
                    if np.hypot(o.pose.pose.position.x - bx, o.pose.pose.position.y - by) < 0.02]
            self.assertEqual(len(near), 1, f"object at {bx}, {by}")
            o = near[0]
            self.assertEqual(o.kind, "object")
            note = result.notes[list(result.objects).index(o)]
            self.assertEqual(o.type, want_type, note)
            self.assertTrue(note.startswith(want_type + ":") or want_type == "unknown", note)
            self.assertEqual(o.pose.header.frame_id, "base")
            got = sorted([o.size.x, o.size.y], reverse=True) + [o.size.z]
            want = sorted(size[:2], reverse=True) + [size[2]]
            for g, w in zip(got, want):
                self.assertAlmostEqual(g, w, delta=0.01,
                                       msg=f"object at {bx}, {by}: {got} vs {want}")
            self.assertAlmostEqual(o.pose.pose.position.z, TABLE_Z + size[2] / 2, delta=0.01)
        latched = rospy.wait_for_message("/tabletop_segmentation/result", SegmentationResult,
                                         timeout=10)
        self.assertEqual(len(latched.objects), 3)
        markers = rospy.wait_for_message("/tabletop_segmentation/markers", MarkerArray, timeout=10)
        self.assertEqual(len(markers.markers), 1 + 1 + 2 * 3)

    def test_2_empty_cloud(self):
        msg = make_cloud(*render(CELL))
        msg.width = msg.height = 0
        msg.row_step = 0
        msg.data = b""
        self.feed(msg)
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.EMPTY_CLOUD, result.message)

    def test_3_all_nan(self):
        points, rgb = render(CELL, width=160, height=120)
        points[:] = np.nan
        self.feed(make_cloud(points, rgb))
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.NO_VALID_POINTS, result.message)

    def test_4_unknown_frame(self):
        self.feed(make_cloud(*render(CELL), frame="nowhere_optical_frame"))
        result, took = self.call()
        self.assertEqual(result.status, SegmentationResult.TF_ERROR, result.message)
        self.assertIn("nowhere_optical_frame", result.message)
        self.assertLess(took, 5.0)

    def test_5_no_horizontal_plane(self):
        # No table; a wall across the view instead.
        wall = [((0.9, 0.0), (0.02, 1.3, 1.2), 0.0, (200, 200, 200))]
        self.feed(make_cloud(*render(wall, table=False)))
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.NO_PLANE, result.message)

    def test_6_bare_table(self):
        self.feed(make_cloud(*render([])))
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.NO_OBJECTS, result.message)
        self.assertAlmostEqual(result.table.pose.pose.position.z, TABLE_Z, delta=0.005)
        self.assertEqual(len(result.objects), 0)

    def test_7_malformed_message(self):
        msg = make_cloud(*render(CELL, width=160, height=120))
        msg.data = msg.data[: len(msg.data) // 2]
        self.feed(msg)
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.NO_VALID_POINTS, result.message)
        self.assertIn("malformed", result.message)

    def test_7b_wrong_fields(self):
        # a cloud whose z is float64, and one without z: refused by name, never read
        msg = make_cloud(*render(CELL, width=160, height=120))
        msg.fields[2].datatype = PointField.FLOAT64
        self.feed(msg)
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.NO_VALID_POINTS, result.message)
        self.assertIn("no float32 field 'z'", result.message)
        msg = make_cloud(*render(CELL, width=160, height=120))
        msg.fields = [f for f in msg.fields if f.name != "z"]
        self.feed(msg)
        result, _ = self.call()
        self.assertIn("no float32 field 'z'", result.message)

    def test_7c_huge_cloud(self):
        # four times a Kinect's 640 x 480 (1.2 M points): answered, within the call's deadline
        self.feed(make_cloud(*render(CELL, width=1280, height=960)))
        result, seconds = self.call(timeout=30.0)
        self.assertEqual(result.status, SegmentationResult.OK, result.message)
        self.assertEqual(len(result.objects), 3)
        self.assertLess(seconds, 60.0)

    def test_8_still_answering(self):
        # After all that, a good cloud still gets a good answer.
        self.feed(make_cloud(*render(CELL)))
        result, _ = self.call()
        self.assertEqual(result.status, SegmentationResult.OK, result.message)
        self.assertEqual(len(result.objects), 3)


if __name__ == "__main__":
    rostest.rosrun("iropro", "perception_node", PerceptionNodeTest)
