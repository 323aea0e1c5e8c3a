"""A private, headless simulated cell: its own ROS master on a free port, the whole stack of
demo.launch (simulator, perception, planner, teaching core, workcell) without run_scenario.

For commands that need a cell of their own (learn_demo --verify, the learning bench) and must
not talk to, or disturb, a stack someone else is running. The master's address is set in this
process's environment before rospy starts, so call start() before rospy.init_node. Only the
process group this starts is ever killed.
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import tempfile
import time
from typing import Optional


def free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def _master(uri: str, timeout: float):
    import xmlrpc.client

    class Timed(xmlrpc.client.Transport):
        def make_connection(self, host):
            conn = super().make_connection(host)
            conn.timeout = timeout
            return conn
    return xmlrpc.client.ServerProxy(uri, transport=Timed())


def master_running(uri: str, timeout: float = 1.0) -> bool:
    """Whether a ROS master answers at uri (without starting rospy)."""
    import xmlrpc.client
    try:
        return _master(uri, timeout).getPid("/probe")[0] == 1
    except (OSError, xmlrpc.client.Error):
        return False


def service_registered(uri: str, service: str, timeout: float = 1.0) -> bool:
    """Whether a service is registered with the master at uri (without starting rospy)."""
    import xmlrpc.client
    try:
        return _master(uri, timeout).lookupService("/probe", service)[0] == 1
    except (OSError, xmlrpc.client.Error):
        return False


class PrivateStack:
    """roslaunch iropro demo.launch run:=false on a private master, in its own process group.

    db_path: the core's database (empty: a temporary one). log: where roslaunch's output goes."""

    def __init__(self, db_path: str = "", log_path: str = "", extra_args=()):
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.tmp = tempfile.mkdtemp(prefix="iropro-private-")
        self.db_path = db_path or os.path.join(self.tmp, "iropro.db")
        self.log_path = log_path or os.path.join(self.tmp, "roslaunch.log")
        self.extra_args = list(extra_args)
        self.proc: Optional[subprocess.Popen] = None

    def start(self, timeout: float = 180.0, say=lambda s: None) -> None:
        env = dict(os.environ)
        env["ROS_MASTER_URI"] = self.uri
        env.setdefault("ROS_HOSTNAME", "127.0.0.1")
        env["ROS_HOME"] = os.path.join(self.tmp, "ros_home")
        env.setdefault("LIBGL_ALWAYS_SOFTWARE", "1")
        os.makedirs(env["ROS_HOME"], exist_ok=True)
        args = ["roslaunch", "-p", str(self.port), "iropro", "demo.launch", "run:=false",
                f"db_path:={self.db_path}",
                f"recordings_dir:={os.path.join(self.tmp, 'recordings')}"] + self.extra_args
        log = open(self.log_path, "w")
        self.proc = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env,
                                     start_new_session=True)
        log.close()
        os.environ["ROS_MASTER_URI"] = self.uri
        os.environ.setdefault("ROS_HOSTNAME", "127.0.0.1")
        say(f"starting a private simulated cell (master {self.uri}, log {self.log_path})")
        deadline = time.monotonic() + timeout
        while not master_running(self.uri):
            self._check_alive()
            if time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"the private cell's master did not come up in {timeout:.0f} "
                                   f"s (log: {self.log_path})")
            time.sleep(0.2)

    def _check_alive(self):
        if self.proc is not None and self.proc.poll() is not None:
            tail = ""
            try:
                with open(self.log_path) as f:
                    tail = "".join(f.readlines()[-15:])
            except OSError:
                pass
            raise RuntimeError(f"the private cell stopped (roslaunch exit "
                               f"{self.proc.returncode}); its log {self.log_path} ends:\n{tail}")

    def wait_for(self, services, timeout: float = 180.0) -> None:
        """Wait (after rospy.init_node) until the services are up."""
        import rospy
        deadline = time.monotonic() + timeout
        for name in services:
            while True:
                self._check_alive()
                try:
                    rospy.wait_for_service(name, timeout=1.0)
                    break
                except rospy.ROSException:
                    if time.monotonic() > deadline:
                        raise RuntimeError(f"{name} did not come up in {timeout:.0f} s (log: "
                                           f"{self.log_path})") from None

    def stop(self) -> None:
        if self.proc is None:
            return
        try:
            os.killpg(self.proc.pid, signal.SIGINT)
            self.proc.wait(timeout=20)
        except ProcessLookupError:
            pass
        except subprocess.TimeoutExpired:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait(timeout=10)
        self.proc = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
