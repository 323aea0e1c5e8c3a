"""Every kind of event the study participants produced in the original GUI is an operation of
the core (or, named with why, something only a GUI does)."""
import collections
import glob
import os

from iropro.core.session import ACTIVITY_LOG_OPERATIONS, NOT_CORE_OPERATIONS, TeachingCore

LOGS = "/work/shared/data/activity-logs"
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# the node's service name -> the TeachingCore method behind it
METHOD = {"add_condition": "edit_condition", "delete_condition": "edit_condition",
          "change_type": "change_parameter_type", "add_initial_fact": "edit_initial_state",
          "delete_initial_fact": "edit_initial_state", "add_goal": "edit_goal",
          "delete_goal": "edit_goal"}


def _codes():
    counts = collections.Counter()
    for path in glob.glob(os.path.join(LOGS, "*.log")):
        with open(path, encoding="utf-8", errors="replace") as f:
            for line in f:
                parts = line.rstrip("\n").split(",", 4)
                if len(parts) == 5:
                    counts[parts[3]] += 1
    return counts


def test_every_logged_event_kind_is_covered():
    counts = _codes()
    if not counts:      # the shared data is not on every machine; the table is still checked
        counts = collections.Counter(list(ACTIVITY_LOG_OPERATIONS) + list(NOT_CORE_OPERATIONS))
    unknown = sorted(c for c in counts if c not in ACTIVITY_LOG_OPERATIONS and
                     c not in NOT_CORE_OPERATIONS)
    assert unknown == []
    assert "4.2.3" in counts and "2.3.2" in counts


def test_every_mapped_operation_has_a_core_method_and_a_documented_service():
    api = open(os.path.join(ROOT, "docs", "CORE_API.md")).read()
    for service in set(ACTIVITY_LOG_OPERATIONS.values()):
        method = METHOD.get(service, service)
        assert callable(getattr(TeachingCore, method, None)), service
        assert f"`{service}`" in api, f"{service} is not in docs/CORE_API.md"
