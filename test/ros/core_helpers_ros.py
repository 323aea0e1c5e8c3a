"""Starting and stopping our own iropro_core process inside a rostest (so a test can kill it)."""
import os
import signal
import subprocess
import time

import rospy


def start_core(db_path, **params):
    args = ["rosrun", "iropro", "iropro_core", "__name:=iropro_core", f"_db_path:={db_path}"]
    args += [f"_{k}:={v}" for k, v in params.items()]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.time() + 60
    while time.time() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"iropro_core exited: {proc.stderr.read().decode()[-2000:]}")
        try:
            rospy.wait_for_service("/iropro_core/list_actions", timeout=1.0)
            return proc
        except rospy.ROSException:
            pass
    raise RuntimeError("iropro_core did not come up in 60 s")


def kill_core(proc, sig=signal.SIGKILL):
    """Kill exactly the process group this test started."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass
    proc.wait(timeout=30)


def simulator_users(sim_ns="/sim"):
    """Which nodes used the simulator's own interface (not the robot's): callers of its
    services and publishers to its teach target (from the simulator's ~callers), and
    publishers/subscribers of any topic under sim_ns (from the master). {node: [what]}."""
    import json
    import rosgraph
    from std_srvs.srv import Trigger
    users = {}
    rospy.wait_for_service(f"{sim_ns}/callers", timeout=10)
    for what, nodes in json.loads(rospy.ServiceProxy(f"{sim_ns}/callers", Trigger)().message
                                  ).items():
        for n in nodes:
            users.setdefault(n, []).append(what)
    pubs, subs, _ = rosgraph.Master(rospy.get_name()).getSystemState()
    for topic, nodes in pubs + subs:
        if topic.startswith(sim_ns + "/"):
            for n in nodes:
                if n != sim_ns:
                    users.setdefault(n, []).append(topic)
    return users
