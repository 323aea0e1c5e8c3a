"""interactive_markers' MenuHandler, with entry ids that keep their meaning across rebuilds.

Menus change after almost every click (a new condition, a deleted action), and rviz may still
show the old menu when the user clicks. A fresh MenuHandler would number the new menu from 1
again, so an old "open action move" id could arrive as "delete action grasp". Here an id belongs
to one (place, command) for the life of the server: an entry that disappears is only hidden and
keeps its command, so a late click does exactly what its title said (and the core refuses it
with the reason if it no longer makes sense); an entry that comes back gets its old id.
"""
from __future__ import annotations

from typing import Callable, Dict, Optional

from interactive_markers.menu_handler import MenuHandler
from visualization_msgs.msg import MenuEntry

from .menu import Command, MenuNode


class StableMenuHandler(MenuHandler):
    def __init__(self, on_select: Callable[[Command, object], None]):
        super().__init__()
        self._on_select = on_select
        self._handles: Dict[str, int] = {}        # entry key -> handle (never reused)
        self._commands: Dict[int, Optional[Command]] = {}

    def rebuild(self, root: MenuNode) -> None:
        """Make the handler show exactly the tree under root (its children are top level)."""
        for ctx in self.entry_contexts_.values():
            ctx.visible = False
            ctx.sub_entries = []
        self.top_level_handles_ = []
        for child in root.children:
            self._place(child, None, "")

    def _place(self, node: MenuNode, parent: Optional[int], parent_key: str) -> None:
        what = node.command.key if node.command is not None and not node.children else \
            "menu:" + node.title
        key = parent_key + "/" + what
        handle = self._handles.get(key)
        if handle is None:
            handle = self.doInsert(node.title, MenuEntry.FEEDBACK, "", self._selected)
            self._handles[key] = handle
        ctx = self.entry_contexts_[handle]
        ctx.title = node.title
        ctx.visible = True
        self._commands[handle] = node.command if not node.children else None
        if parent is None:
            self.top_level_handles_.append(handle)
        else:
            self.entry_contexts_[parent].sub_entries.append(handle)
        for child in node.children:
            self._place(child, handle, key)

    def command_for(self, entry_id: int) -> Optional[Command]:
        return self._commands.get(entry_id)

    def entries(self):
        """The MenuEntry list rviz would get (visible entries, parents first)."""
        out = []
        self.pushMenuEntries(self.top_level_handles_, out, 0)
        return out

    def _selected(self, feedback) -> None:
        cmd = self._commands.get(feedback.menu_entry_id)
        self._on_select(cmd, feedback)
