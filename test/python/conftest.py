import os
import sys

# Unit tests import the package straight from src/ when the devel space is not sourced;
# generated messages (iropro.msg) then come from the devel space only.
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
try:
    import iropro  # noqa: F401  (devel space on PYTHONPATH)
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "src"))

THESIS = os.path.join(ROOT, "test", "data", "thesis")
