"""SQLite persistence: domains, actions, demonstrations, problems, plans, and the session.

Why it is safe to pull the plug: every user operation is ONE transaction (BEGIN IMMEDIATE ...
COMMIT), the journal is write-ahead (WAL) with synchronous=FULL, so a commit is on disk before
the service answers, and a crash (SIGKILL, power) in the middle of an operation rolls that one
operation back on the next open. Rows hold JSON (iropro.core.serialize) so the schema stays
small; the schema version is kept in `meta` and checked on open.

Session rows (`session` table) hold what a restart must restore besides the model: the open
action and problem, a demonstration in progress, the object names the tracker gave, and the
robot's world model.
"""
from __future__ import annotations

import json
import os
import sqlite3
import threading
import time
from contextlib import contextmanager
from typing import Iterator, List, Optional, Tuple

from .errors import CoreError

SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS domains (
    name TEXT PRIMARY KEY, data TEXT NOT NULL, updated REAL NOT NULL);
CREATE TABLE IF NOT EXISTS actions (
    domain TEXT NOT NULL REFERENCES domains(name) ON DELETE CASCADE,
    name TEXT NOT NULL, ord INTEGER NOT NULL, data TEXT NOT NULL, updated REAL NOT NULL,
    PRIMARY KEY (domain, name));
CREATE TABLE IF NOT EXISTS demonstrations (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    domain TEXT NOT NULL, action TEXT NOT NULL, data TEXT NOT NULL, updated REAL NOT NULL,
    FOREIGN KEY (domain, action) REFERENCES actions(domain, name)
        ON DELETE CASCADE ON UPDATE CASCADE);
CREATE TABLE IF NOT EXISTS problems (
    domain TEXT NOT NULL REFERENCES domains(name) ON DELETE CASCADE,
    name TEXT NOT NULL, ord INTEGER NOT NULL, data TEXT NOT NULL, updated REAL NOT NULL,
    PRIMARY KEY (domain, name));
CREATE TABLE IF NOT EXISTS plans (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    domain TEXT NOT NULL, problem TEXT NOT NULL, data TEXT NOT NULL, created REAL NOT NULL,
    FOREIGN KEY (domain, problem) REFERENCES problems(domain, name)
        ON DELETE CASCADE ON UPDATE CASCADE);
CREATE TABLE IF NOT EXISTS session (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS demonstrations_by_action ON demonstrations(domain, action);
CREATE INDEX IF NOT EXISTS plans_by_problem ON plans(domain, problem);
"""


def default_path() -> str:
    home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return os.path.join(home, "iropro.db")


class Store:
    def __init__(self, path: str):
        self.path = path
        folder = os.path.dirname(os.path.abspath(path))
        try:
            os.makedirs(folder, exist_ok=True)
            self._db = sqlite3.connect(path, isolation_level=None, check_same_thread=False,
                                       timeout=10.0)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=FULL")
            self._db.execute("PRAGMA foreign_keys=ON")
        except sqlite3.DatabaseError as exc:
            raise CoreError(f"{path} is not an iropro database ({exc}): move it away or give "
                            f"~db_path another file") from None
        except (OSError, sqlite3.Error) as exc:
            raise CoreError(f"cannot open the database {path}: {exc}") from None
        self._lock = threading.RLock()
        self._depth = 0
        self._open_schema()

    def _open_schema(self):
        try:
            with self.transaction():
                for statement in _SCHEMA.split(";"):
                    if statement.strip():
                        self._db.execute(statement)
                row = self._db.execute("SELECT value FROM meta WHERE key='schema_version'") \
                    .fetchone()
                if row is None:
                    self._db.execute("INSERT INTO meta VALUES ('schema_version', ?)",
                                     (str(SCHEMA_VERSION),))
                elif int(row[0]) > SCHEMA_VERSION:
                    raise CoreError(f"{self.path} was written by a newer iropro (schema "
                                    f"{row[0]}, this one reads up to {SCHEMA_VERSION}): open it "
                                    f"with that version, or give ~db_path another file")
                elif int(row[0]) < SCHEMA_VERSION:
                    self._migrate(int(row[0]))
        except sqlite3.DatabaseError as exc:
            raise CoreError(f"{self.path} is not an iropro database ({exc}): move it away or "
                            f"give ~db_path another file") from None

    def _migrate(self, version: int) -> None:
        # Version 1 is the first schema; later versions add their steps here, oldest first.
        self._db.execute("UPDATE meta SET value=? WHERE key='schema_version'",
                         (str(SCHEMA_VERSION),))

    @property
    def schema_version(self) -> int:
        return int(self._db.execute("SELECT value FROM meta WHERE key='schema_version'")
                   .fetchone()[0])

    def close(self) -> None:
        with self._lock:
            self._db.close()

    @contextmanager
    def transaction(self) -> Iterator[None]:
        """One user operation: nested uses join the outer transaction."""
        with self._lock:
            if self._depth == 0:
                self._db.execute("BEGIN IMMEDIATE")
            self._depth += 1
            try:
                yield
            except BaseException:
                self._depth -= 1
                if self._depth == 0:
                    self._db.execute("ROLLBACK")
                raise
            else:
                self._depth -= 1
                if self._depth == 0:
                    self._db.execute("COMMIT")

    def _x(self, sql: str, args: tuple = ()):
        with self._lock:
            return self._db.execute(sql, args)

    # ---- domains ------------------------------------------------------------------------------
    def put_domain(self, name: str, data: dict) -> None:
        self._x("INSERT INTO domains VALUES (?, ?, ?) ON CONFLICT(name) DO UPDATE SET "
                "data=excluded.data, updated=excluded.updated", (name, json.dumps(data),
                                                                 time.time()))

    def get_domain(self, name: str) -> Optional[dict]:
        row = self._x("SELECT data FROM domains WHERE name=?", (name,)).fetchone()
        return None if row is None else json.loads(row[0])

    # ---- named rows (actions, problems) -------------------------------------------------------
    def _put_named(self, table: str, domain: str, name: str, data: dict) -> None:
        row = self._x(f"SELECT ord FROM {table} WHERE domain=? AND name=?", (domain, name)) \
            .fetchone()
        if row is None:
            ord_ = self._x(f"SELECT COALESCE(MAX(ord), 0) + 1 FROM {table} WHERE domain=?",
                           (domain,)).fetchone()[0]
            self._x(f"INSERT INTO {table} VALUES (?, ?, ?, ?, ?)",
                    (domain, name, ord_, json.dumps(data), time.time()))
        else:
            self._x(f"UPDATE {table} SET data=?, updated=? WHERE domain=? AND name=?",
                    (json.dumps(data), time.time(), domain, name))

    def _get_named(self, table: str, domain: str, name: str) -> Optional[dict]:
        row = self._x(f"SELECT data FROM {table} WHERE domain=? AND name=?", (domain, name)) \
            .fetchone()
        return None if row is None else json.loads(row[0])

    def _names(self, table: str, domain: str) -> List[str]:
        return [r[0] for r in self._x(f"SELECT name FROM {table} WHERE domain=? ORDER BY ord",
                                      (domain,))]

    def _rename(self, table: str, domain: str, old: str, new: str, data: dict) -> None:
        # ON UPDATE CASCADE carries demonstrations / plans along with the new name
        self._x(f"UPDATE {table} SET name=?, data=?, updated=? WHERE domain=? AND name=?",
                (new, json.dumps(data), time.time(), domain, old))

    def put_action(self, domain: str, name: str, data: dict) -> None:
        self._put_named("actions", domain, name, data)

    def get_action(self, domain: str, name: str) -> Optional[dict]:
        return self._get_named("actions", domain, name)

    def action_names(self, domain: str) -> List[str]:
        return self._names("actions", domain)

    def rename_action(self, domain: str, old: str, new: str, data: dict) -> None:
        self._rename("actions", domain, old, new, data)
        for demo_id, d in self._x("SELECT id, data FROM demonstrations WHERE domain=? AND "
                                  "action=?", (domain, new)).fetchall():
            d = json.loads(d)
            d["action"] = new
            self._x("UPDATE demonstrations SET data=? WHERE id=?", (json.dumps(d), demo_id))

    def delete_action(self, domain: str, name: str) -> None:
        self._x("DELETE FROM actions WHERE domain=? AND name=?", (domain, name))

    def put_problem(self, domain: str, name: str, data: dict) -> None:
        self._put_named("problems", domain, name, data)

    def get_problem(self, domain: str, name: str) -> Optional[dict]:
        return self._get_named("problems", domain, name)

    def problem_names(self, domain: str) -> List[str]:
        return self._names("problems", domain)

    def rename_problem(self, domain: str, old: str, new: str, data: dict) -> None:
        self._rename("problems", domain, old, new, data)

    def delete_problem(self, domain: str, name: str) -> None:
        self._x("DELETE FROM problems WHERE domain=? AND name=?", (domain, name))

    # ---- demonstrations and plans -------------------------------------------------------------
    def add_demonstration(self, domain: str, action: str, data: dict) -> int:
        cur = self._x("INSERT INTO demonstrations (domain, action, data, updated) VALUES "
                      "(?, ?, ?, ?)", (domain, action, json.dumps(data), time.time()))
        return int(cur.lastrowid)

    def update_demonstration(self, demo_id: int, data: dict) -> None:
        self._x("UPDATE demonstrations SET data=?, updated=? WHERE id=?",
                (json.dumps(data), time.time(), demo_id))

    def latest_demonstration(self, domain: str, action: str) -> Optional[Tuple[int, dict]]:
        row = self._x("SELECT id, data FROM demonstrations WHERE domain=? AND action=? "
                      "ORDER BY id DESC LIMIT 1", (domain, action)).fetchone()
        return None if row is None else (int(row[0]), json.loads(row[1]))

    def demonstrations(self, domain: str) -> List[Tuple[int, dict]]:
        return [(int(i), json.loads(d)) for i, d in self._x(
            "SELECT id, data FROM demonstrations WHERE domain=? ORDER BY id", (domain,))]

    def add_plan(self, domain: str, problem: str, data: dict) -> int:
        cur = self._x("INSERT INTO plans (domain, problem, data, created) VALUES (?, ?, ?, ?)",
                      (domain, problem, json.dumps(data), time.time()))
        return int(cur.lastrowid)

    def latest_plan(self, domain: str, problem: str) -> Optional[dict]:
        row = self._x("SELECT data FROM plans WHERE domain=? AND problem=? ORDER BY id DESC "
                      "LIMIT 1", (domain, problem)).fetchone()
        return None if row is None else json.loads(row[0])

    def plans(self, domain: str) -> List[dict]:
        return [json.loads(d) for (d,) in self._x(
            "SELECT data FROM plans WHERE domain=? ORDER BY id", (domain,))]

    # ---- session ------------------------------------------------------------------------------
    def put_session(self, key: str, value) -> None:
        if value is None:
            self._x("DELETE FROM session WHERE key=?", (key,))
        else:
            self._x("INSERT INTO session VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET "
                    "value=excluded.value", (key, json.dumps(value)))

    def get_session(self, key: str, default=None):
        row = self._x("SELECT value FROM session WHERE key=?", (key,)).fetchone()
        return default if row is None else json.loads(row[0])

    def integrity(self) -> str:
        return self._x("PRAGMA integrity_check").fetchone()[0]
