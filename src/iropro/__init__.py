"""iropro: teach a Baxter pick-and-place actions by demonstration and reuse them with a planner.

Plain-Python modules here are importable without a ROS master; ROS nodes in scripts/ are thin
wrappers over them. See docs/ARCHITECTURE.md for the map of the package.
"""
import os


def _package_root():
    # In a catkin devel space this __init__ runs from devel/.../iropro with __path__ extended to
    # src/iropro, so look for the checkout (the folder holding package.xml) along __path__.
    for p in list(globals().get("__path__", [])) + [os.path.dirname(__file__)]:
        root = os.path.abspath(os.path.join(os.path.realpath(p), "..", ".."))
        if os.path.isfile(os.path.join(root, "package.xml")):
            return root
    return os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", ".."))


PACKAGE_ROOT = _package_root()


def package_path(*parts):
    """Path of a file shipped with the package (config/, urdf/, ...), found without rospack."""
    return os.path.join(PACKAGE_ROOT, *parts)
