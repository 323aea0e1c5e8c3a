#!/usr/bin/env python3
"""A picture of the GUI at work, and how fast it answers clicks.

    python3 bench/gui_screenshot.py [--out docs/img/gui_menu.png] [--stack full|sim]
                                    [--menu "Actions>Conditions>Add precondition"]

Starts the stack with rviz on a virtual screen (Xvfb, software GL) unless DISPLAY is set,
teaches a move through the GUI exactly as tests/ros/test_gui_loop.py does (drags of the suction
arm's marker, menu clicks; a base from posA to posC), fixes its conditions, makes and solves a
problem, then right-clicks the iRoPro menu button with xdotool, walks the menu with the arrow
keys to the given submenu and saves the screen with ImageMagick's import. Prints a table of the
GUI's answer times (menu selection sent -> its status back, all through ROS topics).

--stack full: launch/iropro.launch (simulator, perception, planner, core, shelf, GUI, rviz);
--stack sim: simulator, core on the simulator's ground truth, GUI and rviz only (no planner:
the problem is left unsolved). Needs xvfb, xdotool, x11-utils, imagemagick.
"""
import argparse
import os
import re
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "test", "ros"))

SIM_STACK = """<launch>
  <include file="$(find iropro)/launch/sim.launch"/>
  <include file="$(find iropro)/launch/core.launch">
    <arg name="db_path" value="{db}"/>
    <arg name="perception" value="ground_truth"/>
  </include>
  <node pkg="iropro" type="workcell_node" name="workcell"/>
  <include file="$(find iropro)/launch/gui.launch"><arg name="user" value="bench"/></include>
  <node pkg="rviz" type="rviz" name="rviz" args="-d $(find iropro)/rviz/iropro.rviz"/>
</launch>
"""


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def free_display():
    for n in range(120, 200):
        if not os.path.exists(f"/tmp/.X11-unix/X{n}") and not os.path.exists(f"/tmp/.X{n}-lock"):
            return n
    raise SystemExit("no free X display number")


def render_area():
    """(x, y, w, h) of rviz's 3D view: OGRE renders into a native window, the largest one
    inside the main window that is narrower and lower than it."""
    out = subprocess.run(["xwininfo", "-root", "-tree"], capture_output=True, text=True).stdout
    wins = [tuple(map(int, m.groups())) for m in
            re.finditer(r"(\d+)x(\d+)\+-?\d+\+-?\d+\s+\+(-?\d+)\+(-?\d+)", out)]
    top = max(wins, key=lambda w: w[0] * w[1])
    inside = [w for w in wins if w[0] < top[0] and w[1] < top[1] and w[0] * w[1] > 10000]
    w, h, x, y = max(inside, key=lambda w: w[0] * w[1])
    return x, y, w, h


def project(point, view, rect):
    """Where rviz's orbit camera shows a point in base, in screen pixels."""
    import numpy as np
    focal, dist, yaw, pitch, fovy = view
    x0, y0, w, h = rect
    cam = np.array(focal) + dist * np.array([np.cos(yaw) * np.cos(pitch),
                                             np.sin(yaw) * np.cos(pitch), np.sin(pitch)])
    f = np.array(focal) - cam
    f /= np.linalg.norm(f)
    r = np.cross(f, [0, 0, 1])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    d = np.array(point) - cam
    t = np.tan(fovy / 2)
    return (int(x0 + w / 2 + (d @ r) / ((d @ f) * t * (w / h)) * w / 2),
            int(y0 + h / 2 - (d @ u) / ((d @ f) * t) * h / 2))


def rviz_view(path):
    import yaml
    v = yaml.safe_load(open(path))["Visualization Manager"]["Views"]["Current"]
    fp = v["Focal Point"]
    return ((fp["X"], fp["Y"], fp["Z"]), v["Distance"], v["Yaw"], v["Pitch"],
            v["Field of View"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "img", "gui_menu.png"))
    ap.add_argument("--stack", choices=("full", "sim"), default="full")
    ap.add_argument("--menu", default="Actions>Conditions>Add precondition>… is clear")
    ap.add_argument("--keep", action="store_true", help="keep the run's logs (ROS_HOME)")
    args = ap.parse_args()
    for tool in ("xdotool", "import", "xwininfo") + (("Xvfb",) if not os.environ.get(
            "DISPLAY") else ()):
        if shutil.which(tool) is None:
            raise SystemExit(f"gui_screenshot: {tool} is not installed (tools/setup_deps.sh)")

    tmp = tempfile.mkdtemp(prefix="iropro-gui-shot-")
    env = dict(os.environ, ROS_HOME=tmp, LIBGL_ALWAYS_SOFTWARE="1")
    port = free_port()
    env["ROS_MASTER_URI"] = f"http://127.0.0.1:{port}"
    os.environ.update(ROS_MASTER_URI=env["ROS_MASTER_URI"], ROS_HOME=tmp)
    procs = []
    try:
        if not os.environ.get("DISPLAY"):
            n = free_display()
            procs.append(subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", "1280x800x24",
                                           "-nolisten", "tcp"], stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, start_new_session=True))
            env["DISPLAY"] = os.environ["DISPLAY"] = f":{n}"
            time.sleep(1.0)
        db = os.path.join(tmp, "iropro.db")
        if args.stack == "full":
            cmd = ["roslaunch", "--port", str(port), "iropro", "iropro.launch", "rviz:=true",
                   f"db_path:={db}", "user:=bench"]
        else:
            launch = os.path.join(tmp, "stack.launch")
            open(launch, "w").write(SIM_STACK.format(db=db))
            cmd = ["roslaunch", "--port", str(port), launch]
        log = open(os.path.join(tmp, "launch.log"), "w")
        procs.append(subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                                      start_new_session=True))
        shoot(args, tmp)
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGINT)
                p.wait(timeout=20)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        if args.keep:
            print(f"logs kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)


def shoot(args, tmp):
    import rospy
    from gui_driver import GuiDriver
    from gui_loop import User

    from iropro.srv import LoadScene
    import rosgraph
    deadline = time.time() + 90
    # wait for the launch's parameters too: a node started before /use_sim_time is set runs on
    # the wall clock, and its pause after the markers appear (interactive_markers ignores a new
    # client for 1 s of ROS time) is then too short whenever the simulator runs slow
    while True:
        try:
            if rosgraph.Master("/gui_screenshot_wait").hasParam("/use_sim_time"):
                rospy.init_node("gui_screenshot", anonymous=True, disable_signals=True)
                break
        except (OSError, rosgraph.MasterException, rospy.ROSException):
            pass
        if time.time() > deadline:
            raise SystemExit("no ROS master (with the stack's parameters) came up")
        time.sleep(0.5)
    t0 = time.time()
    d = GuiDriver()
    d.wait_for_markers("main_menu", "gripper_left", "gripper_right", timeout=120)
    rospy.wait_for_service("/sim/load_scene", timeout=60)
    startup = time.time() - t0
    times = {}

    def timed(label, fn, *a, **kw):
        t = time.time()
        out = fn(*a, **kw)
        times.setdefault(label, []).append(time.time() - t)
        return out

    # time every click the scripted user makes
    plain_click = d.click_id
    d.click_id = lambda marker, entry, timeout=120.0: timed(
        "menu click -> answer", plain_click, marker, entry, timeout)
    user = User(d, "right")
    rospy.ServiceProxy("/sim/load_scene", LoadScene)(
        scene_yaml="objects:\n  - {name: b1, type: base, at: posA}\n")
    t = time.time()
    user.teach_move("posC")
    teach = time.time() - t
    user.ok(d.main("Actions", "Demonstration", "Generate"))
    user.ok(d.main("Actions", "Conditions", "Add precondition", "...", "obj is clear"))
    user.ok(d.main("Actions", "Parameters", "obj (base)", "object"))
    user.ok(d.main("Actions", "Rename action1", "to move-vacuum"))
    # a fuller table for the problem: the base where the demonstration left it, a cube, a roof
    rospy.ServiceProxy("/sim/load_scene", LoadScene)(
        scene_yaml="objects:\n  - {name: b1, type: base, at: posC}\n"
                   "  - {name: c1, type: cube, at: posB}\n  - {name: r1, type: roof, at: posM}\n")
    user.ok(d.main("Problems", "New problem"))
    user.ok(d.main("Problems", "Detect initial state", "with the camera"))
    from iropro.msg import Problem
    prob = rospy.wait_for_message("/iropro_core/current_problem", Problem, timeout=10)
    base = [o.name for o in prob.objects if o.type == "base"][0]
    user.ok(d.main("Problems", "Goal", "Add a goal fact", "...", f"{base} is on posA"))
    solved = d.main("Problems", "Solve problem1")
    t = time.time()
    d.click_id = plain_click
    d.main("View", "[ ] action model")
    time.sleep(2.0)
    # open the menu as a user would: right-click the button, then arrow keys to the submenu
    from iropro.gui import markers
    rect = render_area()
    view = rviz_view(os.path.join(ROOT, "rviz", "iropro.rviz"))
    menu_at = rospy.get_param("/gui/menu_position", [0.6, -1.55, 0.25])
    x, y = project(menu_at, view, rect)
    env = dict(os.environ)
    subprocess.run(["xdotool", "mousemove", str(x), str(y), "click", "3"], env=env, check=True)
    time.sleep(1.0)
    path = [p.strip() for p in args.menu.split(">") if p.strip()]
    entries = d.entries(markers.MAIN_MENU)
    parent = 0
    keys = []
    for level, title in enumerate(path):
        kids = [e for e in entries if e.parent_id == parent]
        idx = next((i for i, e in enumerate(kids) if e.title.startswith(title)), None)
        if idx is None:
            raise SystemExit(f"no menu entry '{title}' (have {[e.title for e in kids]})")
        # the first Down highlights the top entry; an opened submenu starts on its first
        keys += ["Down"] * (idx + (1 if level == 0 else 0)) + ["Right"]
        parent = kids[idx].id
    for k in keys:
        subprocess.run(["xdotool", "key", k], env=env, check=True)
        time.sleep(0.25)
    time.sleep(1.5)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    subprocess.run(["import", "-window", "root", args.out], env=env, check=True)
    shot = time.time() - t
    subprocess.run(["xdotool", "key", "Escape", "Escape", "Escape", "Escape", "Escape"], env=env)

    load = os.getloadavg()
    clicks = times.get("menu click -> answer", [])
    print(f"GUI screenshot ({args.stack} stack): {args.out}; load average "
          f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores")
    print(f"{'measurement':44s} {'value':>12s}")
    print("-" * 57)
    print(f"{'start-up until the GUI has its markers, s':44s} {startup:12.1f}")
    print(f"{'teaching a move by dragging (8 keyframes), s':44s} {teach:12.1f}")
    if clicks:
        print(f"{'menu clicks timed':44s} {len(clicks):12d}")
        print(f"{'click -> answer, median s':44s} {statistics.median(clicks):12.3f}")
        print(f"{'click -> answer, max s':44s} {max(clicks):12.3f}")
    print(f"{'solve: ' + solved.text[:36]:44s} {'':>12s}")
    print(f"{'menu opened and saved, s':44s} {shot:12.1f}")
    print(f"menu walked: {' > '.join(path)}; button at pixel ({x}, {y}) of {rect}")


if __name__ == "__main__":
    main()
