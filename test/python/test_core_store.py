"""The database: schema version, one transaction per operation, and a SIGKILL in the middle of
saving loses nothing that was saved before."""
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time

import pytest
from core_helpers import CELL, ROOT

from iropro.core.errors import CoreError
from iropro.core.session import TeachingCore
from iropro.core.store import SCHEMA_VERSION, Store


def test_a_new_database_has_the_schema_version(tmp_path):
    s = Store(str(tmp_path / "a.db"))
    assert s.schema_version == SCHEMA_VERSION == 1
    assert s.integrity() == "ok"


def test_a_newer_or_foreign_database_is_refused_with_a_message(tmp_path):
    path = tmp_path / "new.db"
    Store(str(path)).close()
    db = sqlite3.connect(str(path))
    db.execute("UPDATE meta SET value='7' WHERE key='schema_version'")
    db.commit()
    db.close()
    with pytest.raises(CoreError, match="written by a newer iropro \\(schema 7, this one reads up "
                                        "to 1\\)"):
        Store(str(path))
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"this is not sqlite at all" * 100)
    with pytest.raises(CoreError, match="is not an iropro database"):
        Store(str(junk))
    with pytest.raises(CoreError, match="cannot open the database"):
        Store("/proc/nope/iropro.db")


def test_a_failed_operation_is_rolled_back(tmp_path):
    s = Store(str(tmp_path / "a.db"))
    with pytest.raises(RuntimeError):
        with s.transaction():
            s.put_domain("d", {})
            s.put_action("d", "kept-not", {"name": "kept-not"})
            raise RuntimeError("boom")
    assert s.get_domain("d") is None and s.action_names("d") == []
    with s.transaction():
        s.put_domain("d", {})
        with s.transaction():          # nested: joins the outer one
            s.put_action("d", "a", {"name": "a"})
    assert s.action_names("d") == ["a"]


def test_renaming_an_action_carries_its_demonstrations(tmp_path):
    s = Store(str(tmp_path / "a.db"))
    with s.transaction():
        s.put_domain("d", {})
        s.put_action("d", "a", {"name": "a"})
        s.add_demonstration("d", "a", {"action": "a"})
        s.rename_action("d", "a", "b", {"name": "b"})
    assert s.latest_demonstration("d", "b")[1]["action"] == "b"
    assert s.latest_demonstration("d", "a") is None
    with s.transaction():
        s.delete_action("d", "b")
    assert s.demonstrations("d") == []           # deleted with their action


WRITER = textwrap.dedent("""
    import sys
    sys.path.insert(0, {src!r})
    from iropro import workcell
    from iropro.core.session import TeachingCore
    from iropro.core.store import Store
    core = TeachingCore(workcell.load(), Store({db!r}))
    i = int({start})
    while True:
        core.add_action(f"a{{i}}", "left")
        # a second, bigger operation per action: the kill often lands inside one
        core.copy_action(f"a{{i}}", f"c{{i}}")
        print(i, flush=True)
        i += 1
""")


@pytest.mark.parametrize("round_", range(2))
def test_sigkill_during_saving_loses_nothing_saved_before(tmp_path, round_):
    db = str(tmp_path / "crash.db")
    acked = -1
    start = 0
    for attempt in range(3):       # kill it three times, restarting each time
        code = WRITER.format(src=os.path.join(ROOT, "src"), db=db, start=start)
        proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        target = 5 + 7 * round_ + 3 * attempt
        while True:
            line = proc.stdout.readline()
            if not line:
                raise AssertionError(f"writer died: {proc.stderr.read()}")
            acked = int(line)
            if acked >= start + target:
                break
        time.sleep(0.001 * (round_ + attempt))       # land somewhere inside the next ops
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        store = Store(db)
        assert store.integrity() == "ok"
        names = set(store.action_names("iropro"))
        for i in range(acked + 1):
            assert f"a{i}" in names and f"c{i}" in names, f"lost a{i} / c{i}"
        # at most the operations in progress are missing, never a half-written row
        for n in names:
            assert store.get_action("iropro", n)["name"] == n
        store.close()
        start = max(int(n[1:]) for n in names if n.startswith("a")) + 1
        # an a without its c is the one operation in progress when it died: finish it
        core = TeachingCore(CELL, Store(db))
        for n in sorted(names):
            if n.startswith("a") and f"c{n[1:]}" not in names:
                core.copy_action(n, f"c{n[1:]}")
        core.store.close()
