"""Whether the process behind a ROS node is still the one we started talking to.

A long wait on another node (a trajectory on the robot's action server, a plan's execution on
the core's) must end when that node dies, and say so, instead of waiting for a result that will
never come. Neither the master nor actionlib notices a SIGKILLed process (roslaunch may even
respawn it under the same name), and a status-message timeout would fire on a merely slow
machine or stop with the simulated clock. So the waiter asks the node's own XML-RPC server for
its pid: a dead process refuses the connection at once, a respawned one answers from a new
address or with a new pid, and a busy but live one is given the benefit of the doubt.
"""
import socket
import xmlrpc.client
from typing import Optional

CALLER = "/iropro_liveness"


class _Transport(xmlrpc.client.Transport):
    def __init__(self, timeout: float):
        super().__init__()
        self.timeout = timeout

    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = self.timeout
        return conn


def _pid(uri: str, timeout: float) -> Optional[int]:
    """The pid the node at uri reports; None when nothing listens there any more. A timeout (a
    live process too busy to answer) raises socket.timeout for the caller to tolerate."""
    proxy = xmlrpc.client.ServerProxy(uri, transport=_Transport(timeout))
    try:
        code, _, pid = proxy.getPid(CALLER)
    except (ConnectionRefusedError, ConnectionResetError, BrokenPipeError):
        return None
    except socket.timeout:
        raise
    except OSError:
        return None
    return int(pid) if code == 1 else None


class NodeWatch:
    """Remembers a node's address and pid (`watch`), then tells whether it went away (`gone`)."""

    def __init__(self, node: str, master_uri: Optional[str] = None, timeout: float = 1.0):
        import rosgraph
        self.node = node
        self.timeout = timeout
        self.uri = ""
        self.pid: Optional[int] = None
        try:
            self.uri = rosgraph.Master(CALLER, master_uri=master_uri).lookupNode(node)
            self.pid = _pid(self.uri, timeout)
        except (rosgraph.MasterError, OSError, socket.timeout):
            self.uri, self.pid = "", None

    @property
    def known(self) -> bool:
        return self.pid is not None

    def gone(self) -> bool:
        """True when the watched process has died or been replaced; False while it answers, or
        is too busy to answer within the timeout, or was never known."""
        if not self.known:
            return False
        try:
            return _pid(self.uri, self.timeout) != self.pid
        except socket.timeout:
            return False


def answers(uri: str, timeout: float = 1.0) -> bool:
    """Whether a process listens at a node's address: one that answers (or is too busy to
    answer within the timeout) is running; a refused connection means it has died."""
    try:
        return _pid(uri, timeout) is not None
    except socket.timeout:
        return True


def running(node: str, master_uri: Optional[str] = None, timeout: float = 1.0) -> bool:
    """Whether the node is running now: registered with the master and its process answering
    there (a SIGKILLed node stays registered until it is respawned, so asking the master alone
    is not enough)."""
    import rosgraph
    try:
        uri = rosgraph.Master(CALLER, master_uri=master_uri).lookupNode(node)
    except (rosgraph.MasterError, OSError, socket.timeout):
        return False
    return answers(uri, timeout)


def server_node(simple_action_client) -> str:
    """The node serving a (connected) actionlib SimpleActionClient's action, or ''."""
    msg = getattr(simple_action_client.action_client, "last_status_msg", None)
    header = getattr(msg, "_connection_header", None) or {}
    return header.get("callerid", "")
