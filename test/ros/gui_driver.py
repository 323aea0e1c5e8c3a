"""A stand-in for rviz: talks to the GUI's interactive-marker server exactly as rviz does.

It keeps its own copy of the markers from <server>/update_full and <server>/update (as rviz's
interactive-marker client does), finds a menu entry by its titles in the menu the server last
published, and sends what rviz sends: InteractiveMarkerFeedback on <server>/feedback with
MENU_SELECT (the entry's id) or POSE_UPDATE (a dragged pose). The outcome of a click is the
GUI's status for that click (<server>/status, iropro/GuiStatus, source "<marker>/<entry id>").
"""
import threading
import time

import rospy
from geometry_msgs.msg import Point, Pose, Quaternion
from visualization_msgs.msg import (InteractiveMarkerFeedback, InteractiveMarkerInit,
                                    InteractiveMarkerUpdate, MarkerArray)

from iropro.msg import GuiStatus


class GuiDriver:
    def __init__(self, server="/iropro_gui", client_id="/test_rviz/InteractiveMarkers"):
        self.server = server
        self.client_id = client_id
        self.markers = {}
        self.statuses = []
        self.panels = {}
        self.lock = threading.Lock()
        self.pub = rospy.Publisher(f"{server}/feedback", InteractiveMarkerFeedback,
                                   queue_size=20)
        rospy.Subscriber(f"{server}/update_full", InteractiveMarkerInit, self._init,
                         queue_size=5)
        rospy.Subscriber(f"{server}/update", InteractiveMarkerUpdate, self._update,
                         queue_size=100)
        rospy.Subscriber(f"{server}/status", GuiStatus, self._status, queue_size=100)
        rospy.Subscriber(f"{server}/panels", MarkerArray, self._panels, queue_size=5)

    # ---- what the server publishes --------------------------------------------------------
    def _init(self, msg):
        with self.lock:
            self.markers = {m.name: m for m in msg.markers}

    def _update(self, msg):
        with self.lock:
            for m in msg.markers:
                self.markers[m.name] = m
            for p in msg.poses:
                if p.name in self.markers:
                    self.markers[p.name].pose = p.pose
            for name in msg.erases:
                self.markers.pop(name, None)

    def _status(self, msg):
        with self.lock:
            self.statuses.append(msg)

    def _panels(self, msg):
        lines = {}
        for m in msg.markers:
            if m.action == 0 and m.text:
                lines.setdefault(m.ns, []).append((m.id, m.text, (m.color.r, m.color.g,
                                                                  m.color.b)))
        with self.lock:
            self.panels = {ns: [t for _, t, _ in sorted(v)] for ns, v in lines.items()}
            self.panel_colors = {ns: [c for _, _, c in sorted(v)] for ns, v in lines.items()}

    def wait_for_markers(self, *names, timeout=30.0):
        """Until the server has sent these markers with their menus and hears our feedback."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            with self.lock:
                ready = all(n in self.markers and self.markers[n].menu_entries
                            for n in names) and self.pub.get_num_connections() > 0
            if ready:
                # interactive_markers' server drops a new client's feedback for 1 s (ROS time)
                # after a marker is created; rviz's first clicks would be lost the same way
                rospy.sleep(1.2)
                return
            time.sleep(0.1)
        raise AssertionError(f"the GUI did not publish {names} with menus in {timeout} s "
                             f"(have {sorted(self.markers)})")

    def panel(self, name):
        with self.lock:
            return list(self.panels.get(name, []))

    def status(self):
        with self.lock:
            return self.statuses[-1] if self.statuses else None

    # ---- menus ----------------------------------------------------------------------------
    def entries(self, marker):
        with self.lock:
            m = self.markers.get(marker)
            return list(m.menu_entries) if m is not None else []

    def menu_text(self, marker):
        entries = self.entries(marker)
        kids = {}
        for e in entries:
            kids.setdefault(e.parent_id, []).append(e)
        out = []

        def walk(parent, depth):
            for e in kids.get(parent, []):
                out.append("  " * depth + e.title)
                walk(e.id, depth + 1)
        walk(0, 0)
        return "\n".join(out)

    def entry_id(self, marker, *path):
        """The id of the entry at a path of titles (exact, else prefix). A path element "..."
        followed by a title finds that title anywhere below."""
        entries = self.entries(marker)
        kids = {}
        for e in entries:
            kids.setdefault(e.parent_id, []).append(e)
        parent = 0
        path = list(path)
        while path:
            title = path.pop(0)
            if title == "...":
                want = path.pop(0)
                stack, found = [parent], None
                while stack and found is None:
                    for e in kids.get(stack.pop(0), []):
                        if e.title == want and e.id not in kids:
                            found = e
                            break
                        stack.append(e.id)
                if found is None:
                    raise AssertionError(f"no '{want}' under that menu of {marker}:\n"
                                         f"{self.menu_text(marker)}")
                parent = found.id
                continue
            here = kids.get(parent, [])
            match = [e for e in here if e.title == title] or \
                [e for e in here if e.title.startswith(title)]
            if not match:
                raise AssertionError(f"no menu entry '{title}' in {marker} (at "
                                     f"{[e.title for e in here]}):\n{self.menu_text(marker)}")
            parent = match[0].id
        return parent

    def _feedback(self, marker, event, **kw):
        fb = InteractiveMarkerFeedback()
        fb.header.frame_id = "base"
        fb.header.stamp = rospy.Time.now()
        fb.client_id = self.client_id
        fb.marker_name = marker
        fb.event_type = event
        for k, v in kw.items():
            setattr(fb, k, v)
        self.pub.publish(fb)

    def send(self, marker, *path):
        """Select a menu entry (as rviz does) without waiting: (source, statuses seen)."""
        entry_id = self.entry_id(marker, *path)
        return self.send_id(marker, entry_id)

    def send_id(self, marker, entry_id):
        with self.lock:
            seen = len(self.statuses)
        self._feedback(marker, InteractiveMarkerFeedback.MENU_SELECT, menu_entry_id=entry_id)
        return f"{marker}/{entry_id}", seen

    def answer(self, source, seen, timeout=120.0):
        """The GUI's final word (not "busy") about a click sent with send()."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            with self.lock:
                new = [s for s in self.statuses[seen:] if s.source == source and
                       s.level != "busy"]
            if new:
                return new[0]
            time.sleep(0.05)
        raise AssertionError(f"no answer from the GUI to {source} in {timeout} s (last status: "
                             f"{self.status().text if self.status() else None})")

    def click_id(self, marker, entry_id, timeout=120.0):
        """Select a menu entry by id and wait for what the GUI says about it."""
        return self.answer(*self.send_id(marker, entry_id), timeout=timeout)

    def click(self, marker, *path, timeout=120.0):
        return self.click_id(marker, self.entry_id(marker, *path), timeout)

    def main(self, *path, timeout=120.0):
        return self.click("main_menu", *path, timeout=timeout)

    def gripper(self, arm, *path, timeout=60.0):
        return self.click(f"gripper_{arm}", *path, timeout=timeout)

    def drag(self, arm, position, orientation):
        """One POSE_UPDATE of the gripper marker, in base (as rviz sends while dragging)."""
        p = Pose(Point(*position), Quaternion(*orientation))
        self._feedback(f"gripper_{arm}", InteractiveMarkerFeedback.POSE_UPDATE, pose=p)

    def marker_pose(self, marker):
        with self.lock:
            m = self.markers.get(marker)
            if m is None:
                return None
            p = m.pose
            return ((p.position.x, p.position.y, p.position.z),
                    (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w))
