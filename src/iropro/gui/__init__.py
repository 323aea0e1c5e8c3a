"""The rviz teaching interface: interactive markers for the whole teach-plan-execute loop.

Plain modules (tested without a master) hold everything the GUI decides: which menus to offer
(menu.py, facts.py, names.py), what the text panels say (panels.py), what marker messages look
like (markers.py), and which core service each click reaches (controller.py). node.py is the
thin interactive-marker server; it only moves messages between rviz, the core and these modules.
The GUI keeps no work of its own: every edit is a call to an iropro_core service, and what it
shows is rebuilt from the core's latched topics and replies (view.py).
"""
