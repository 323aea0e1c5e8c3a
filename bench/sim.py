#!/usr/bin/env python3
"""Simulator benchmark: physics rate, camera render time and real-time factor, as a table.

    python3 bench/sim.py [--seconds S] [--no-ros]

Real-time factor = simulated seconds / wall seconds while the camera streams at 10 Hz of
simulated time and an arm follows a trajectory (>= 1 means the simulator keeps up in real-time
mode). It is measured twice: on the plain modules (render + cloud and image messages built,
not sent) and on the running sim_node (roslaunch with ~realtime false on a private master, a
subscriber taking every cloud). Prints the machine's load average: timings on a shared machine
are noisy.
"""
import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import iropro  # noqa: F401  (the devel space: it also has the generated messages)
except ImportError:
    sys.path.insert(0, os.path.join(HERE, "..", "src"))

from iropro import workcell  # noqa: E402
from iropro.sim import scene as scene_mod  # noqa: E402
from iropro.sim.camera import Kinect  # noqa: E402
from iropro.sim.simulator import DOWN, Simulator  # noqa: E402

RESOLUTIONS = ((320, 240), (640, 480))
SCENE = """objects:
  - {name: c1, type: cube, at: posA}
  - {name: c2, type: cube, on: c1}
  - {name: b1, type: base, at: posB}
  - {name: r1, type: roof, at: posC}
  - {name: c3, type: cube, at: posM}"""


def busy_arm(sim):
    """Keep the left arm moving between two poses over the table."""
    T = sim.cell.table.height
    targets = [(0.70, 0.20, T + 0.20), (0.60, -0.05, T + 0.12)]
    state = {"k": 0}

    def tick():
        if not sim.followers["left"].active:
            state["k"] ^= 1
            sim.follow("left", sim.goal_to_pose("left", targets[state["k"]], DOWN, 0.7))
    return tick


def plain_rtf(cell, width, height, seconds, messages):
    sim = Simulator(cell, camera_width=width, camera_height=height)
    sim.load_scene(scene_mod.load_text(SCENE, cell))
    tick = busy_arm(sim)
    renders, packs = [], []
    next_cam = sim.time
    t0, s0 = time.perf_counter(), sim.time
    while sim.time - s0 < seconds:
        tick()
        sim.step()
        if sim.time >= next_cam:
            a = time.perf_counter()
            frame = sim.capture()
            b = time.perf_counter()
            if messages is not None:
                messages(frame)
            renders.append(b - a)
            packs.append(time.perf_counter() - b)
            next_cam += 0.1
    rtf = (sim.time - s0) / (time.perf_counter() - t0)
    renderer = sim.world.renderer
    sim.close()
    return rtf, statistics.median(renders) * 1000, statistics.median(packs) * 1000, renderer


def physics_rate(cell, seconds):
    sim = Simulator(cell, camera=False)
    sim.load_scene(scene_mod.load_text(SCENE, cell))
    tick = busy_arm(sim)
    n = int(seconds / sim.dt)
    t0 = time.perf_counter()
    for _ in range(n):
        tick()
        sim.step()
    rate = n / (time.perf_counter() - t0)
    sim.close()
    return rate


def tiny_render_ms(cell, width, height, n=5):
    sim = Simulator(cell, camera=False)
    sim.load_scene(scene_mod.load_text(SCENE, cell))
    cam = Kinect(sim.world.p, cell.camera, width, height, hardware_gl=False)
    cam.render()
    times = []
    for _ in range(n):
        a = time.perf_counter()
        cam.render()
        times.append(time.perf_counter() - a)
    sim.close()
    return statistics.median(times) * 1000


def ros_messages():
    try:
        import rospy
        from iropro.sim.node import cloud_message, image_message
    except ImportError:
        return None

    def build(frame):
        stamp = rospy.Time.from_sec(1.0)
        cloud_message(frame, "camera_rgb_optical_frame", stamp).data
        image_message(frame, "camera_rgb_optical_frame", stamp)
    return build


def node_rtf(width, height, seconds):
    """Real-time factor of the running node, unpaced, with the cloud subscribed: measured by a
    child process (rospy connects to one master per process)."""
    r = subprocess.run([sys.executable, os.path.abspath(__file__), "--measure-node", str(width),
                        str(height), str(seconds)], capture_output=True, text=True, timeout=300)
    words = r.stdout.strip().split(None, 1)
    if r.returncode != 0 or not words:
        return None, (r.stderr.strip().splitlines() or ["failed"])[-1]
    return float(words[0]), words[1] if len(words) > 1 else ""


def measure_node(width, height, seconds):
    import rosgraph
    import rospy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import PointCloud2
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    os.environ["ROS_MASTER_URI"] = f"http://127.0.0.1:{port}"
    log = tempfile.NamedTemporaryFile(prefix="iropro-bench-sim-", suffix=".log", delete=False)
    proc = subprocess.Popen(["roslaunch", "-p", str(port), "iropro", "sim.launch",
                             "realtime:=false", f"camera_width:={width}",
                             f"camera_height:={height}"],
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                rosgraph.Master("/bench_sim").getPid()
                break
            except Exception:
                if time.monotonic() > deadline:
                    raise SystemExit(f"no ROS master (log {log.name})")
                time.sleep(0.5)
        rospy.init_node("bench_sim", disable_signals=True)
        clouds, last = [], {}
        rospy.Subscriber("/camera/depth_registered/points", PointCloud2,
                         lambda m: clouds.append(1), queue_size=1)
        rospy.Subscriber("/clock", Clock, lambda m: last.__setitem__("t", m.clock.to_sec()),
                         queue_size=1)
        deadline = time.monotonic() + 60
        while len(clouds) < 3:
            if time.monotonic() > deadline:
                raise SystemExit(f"the node did not stream (log {log.name})")
            time.sleep(0.2)
        s0, w0, c0 = last["t"], time.monotonic(), len(clouds)
        time.sleep(seconds)
        s1, w1, c1 = last["t"], time.monotonic(), len(clouds)
        print(f"{(s1 - s0) / (w1 - w0):.3f} {(c1 - c0) / (s1 - s0):.1f} clouds received per "
              "simulated second (arms idle)")
    finally:
        os.killpg(proc.pid, 2)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per measurement")
    ap.add_argument("--no-ros", action="store_true", help="skip the running-node measurement")
    ap.add_argument("--measure-node", nargs=3, metavar=("W", "H", "S"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure_node:
        w, h, secs = args.measure_node
        return measure_node(int(w), int(h), float(secs))
    # pybullet's C code prints to stdout: keep stdout for the table.
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    cell = workcell.load()
    load0 = os.getloadavg()
    rate = physics_rate(cell, args.seconds)
    rows = {}
    messages = ros_messages()
    for w, h in RESOLUTIONS:
        rtf, render, pack, renderer = plain_rtf(cell, w, h, args.seconds, messages)
        rows[(w, h)] = {"render": render, "pack": pack, "rtf": rtf, "renderer": renderer,
                        "tiny": tiny_render_ms(cell, w, h)}
    node = {}
    if not args.no_ros:
        # the node's measurements last (they launch processes); one resolution at a time
        for w, h in RESOLUTIONS:
            node[(w, h)] = node_rtf(w, h, max(10.0, args.seconds))
    load1 = os.getloadavg()

    def cells(key, fmt):
        return " | ".join(fmt.format(rows[r][key]) for r in RESOLUTIONS)

    renderer = rows[RESOLUTIONS[0]]["renderer"]
    out.write(f"iropro simulator benchmark: {os.cpu_count()} cores, load average "
              f"{load0[0]:.2f} / {load0[1]:.2f} / {load0[2]:.2f} (1/5/15 min) at start, "
              f"{load1[0]:.2f} at the end; camera renderer: {renderer}\n\n")
    out.write("| measurement | 320x240 | 640x480 |\n| --- | ---: | ---: |\n")
    out.write(f"| camera render ({renderer}), median ms | {cells('render', '{:.1f}')} |\n")
    out.write(f"| camera render (TinyRenderer, CPU), median ms | {cells('tiny', '{:.1f}')} |\n")
    if messages is not None:
        out.write(f"| cloud + image messages built, median ms | {cells('pack', '{:.1f}')} |\n")
    out.write("| real-time factor, camera at 10 Hz, arm moving (modules) | "
              f"{cells('rtf', '{:.2f}')} |\n")
    if node:
        vals = " | ".join("n/a" if node[r][0] is None else f"{node[r][0]:.2f}" for r in RESOLUTIONS)
        out.write("| real-time factor, sim_node unpaced, cloud subscribed, arms idle (ROS) | "
                  f"{vals} |\n")
    out.write(f"\nphysics: {rate:.0f} steps per wall second at 240 Hz = {rate / 240:.1f} x real "
              f"time with no camera (5 objects, one arm moving)\n")
    for r, (v, note) in node.items():
        out.write(f"sim_node {r[0]}x{r[1]}: {note}\n")
    out.flush()


if __name__ == "__main__":
    main()
