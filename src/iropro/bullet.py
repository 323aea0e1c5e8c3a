"""pybullet bound to one physics client.

pybullet_utils.BulletClient inspects every attribute on every call; in the simulator's hot loop
(thousands of calls per simulated second) that costs more than the physics. This client binds
each function once, on first use, and then calls it directly.
"""
import contextlib
import functools
import os
import sys

import pybullet


class PhysicsClient:
    def __init__(self, mode=pybullet.DIRECT, options=""):
        self.id = pybullet.connect(mode, options=options)
        if self.id < 0:
            raise RuntimeError("pybullet: cannot connect (is another GUI window open?)")

    def __getattr__(self, name):
        attribute = getattr(pybullet, name)
        if callable(attribute) and type(attribute).__name__ == "builtin_function_or_method":
            attribute = functools.partial(attribute, physicsClientId=self.id)
            self.__dict__[name] = attribute
        return attribute

    def disconnect(self):
        if self.id >= 0:
            try:
                pybullet.disconnect(physicsClientId=self.id)
            except pybullet.error:
                pass
        self.id = -1


@contextlib.contextmanager
def quiet_stdout():
    """Silence what pybullet's C code prints to stdout (URDF merge notes, EGL banners) while
    loading: it would otherwise mix into command output such as replay_demo's JSON line."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:          # no stdout at all
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)
