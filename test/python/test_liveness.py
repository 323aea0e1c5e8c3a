"""NodeWatch against real XML-RPC servers standing in for a node's (no ROS master needed: the
watch is given the node's address directly): alive, killed, replaced, and too busy to answer."""
import threading
import time
from xmlrpc.server import SimpleXMLRPCServer

from iropro import liveness


class FakeNode:
    def __init__(self, pid, delay=0.0):
        self.server = SimpleXMLRPCServer(("127.0.0.1", 0), logRequests=False, allow_none=True)
        self.server.register_function(self.get_pid, "getPid")
        self.pid, self.delay = pid, delay
        self.uri = f"http://127.0.0.1:{self.server.server_address[1]}/"
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()

    def get_pid(self, caller):
        time.sleep(self.delay)
        return [1, "", self.pid]

    def kill(self):
        self.server.shutdown()
        self.server.server_close()


def watch_of(node, timeout=0.5):
    w = liveness.NodeWatch.__new__(liveness.NodeWatch)
    w.node, w.timeout, w.uri = "/fake", timeout, node.uri
    w.pid = liveness._pid(node.uri, timeout)
    return w


def test_alive_then_killed():
    node = FakeNode(4242)
    w = watch_of(node)
    assert w.known and w.pid == 4242
    assert not w.gone()
    node.kill()
    assert w.gone()


def test_replaced_by_another_process_on_the_same_address():
    node = FakeNode(100)
    w = watch_of(node)
    node.pid = 101                      # what a respawn looks like if the port were reused
    assert w.gone()


def test_a_busy_node_is_not_called_dead():
    node = FakeNode(7)
    w = watch_of(node, timeout=0.2)
    node.delay = 0.6
    try:
        assert not w.gone()
    finally:
        node.delay = 0.0
        node.kill()


def test_an_unknown_node_is_never_reported_gone():
    w = liveness.NodeWatch("/nobody", master_uri="http://127.0.0.1:9/")
    assert not w.known and not w.gone()


def test_answers_while_alive_or_busy_not_once_killed():
    busy = FakeNode(9, delay=0.6)
    try:
        assert liveness.answers(busy.uri, timeout=0.2)   # busy: given the benefit of the doubt
    finally:
        busy.kill()
    node = FakeNode(10)
    assert liveness.answers(node.uri, timeout=0.5)
    node.kill()
    assert not liveness.answers(node.uri, timeout=0.5)


def test_a_node_the_master_does_not_know_is_not_running():
    assert not liveness.running("/nobody", master_uri="http://127.0.0.1:9/")
