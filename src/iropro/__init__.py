"""iropro: teach a Baxter pick-and-place actions by demonstration and reuse them with a planner.

Plain-Python modules here are importable without a ROS master; ROS nodes in scripts/ are thin
wrappers over them. See docs/ARCHITECTURE.md for the map of the package.
"""
import functools
import os


class PackageNotFound(RuntimeError):
    """The package's files (config/, urdf/, ...) cannot be located."""


@functools.lru_cache(maxsize=None)
def share_dir() -> str:
    """The package's folder as ROS knows it: rospkg on ROS_PACKAGE_PATH finds the source
    checkout in a devel space and <prefix>/share/iropro in an install space (whichever
    setup.bash was sourced). IROPRO_SHARE_DIR, when set, names it explicitly."""
    override = os.environ.get("IROPRO_SHARE_DIR")
    if override:
        return os.path.abspath(override)
    try:
        import rospkg
    except ImportError:
        raise PackageNotFound("rospkg is not installed (Debian: python3-rospkg), so the "
                              "iropro package's files cannot be found") from None
    try:
        return rospkg.RosPack().get_path("iropro")
    except rospkg.ResourceNotFound:
        raise PackageNotFound(
            "the iropro package is not on ROS_PACKAGE_PATH "
            f"({os.environ.get('ROS_PACKAGE_PATH', 'unset')}): source the workspace "
            "(ws/devel/setup.bash, or <prefix>/setup.bash of an install) or set "
            "IROPRO_SHARE_DIR") from None


def package_path(*parts):
    """Path of a file shipped with the package (config/, urdf/, scenarios/, ...)."""
    return os.path.join(share_dir(), *parts)


def __getattr__(name):
    # PACKAGE_ROOT, looked up on first use (PEP 562) so importing iropro costs nothing
    if name == "PACKAGE_ROOT":
        return share_dir()
    raise AttributeError(f"module 'iropro' has no attribute {name!r}")
