"""One writer per run folder: ``run.lock``, a JSON file naming the process that writes.

``run.lock`` holds ``{"host": socket.gethostname(), "pid": os.getpid(), "started": ISO
time, "argv": sys.argv}``; it is created with ``O_CREAT | O_EXCL`` (only one process can
create it) and removed when the run ends, however it ends but SIGKILL.  A second writer
finds it and is refused (:class:`RunLockedError`) while its owner is alive.  A lock left
by a dead process on the same host (its pid no longer exists) is stale and taken over; a
lock from another host cannot be checked and is refused with the advice to remove it by
hand once that run is known to be dead.  Creating the lock is also the first write into
the folder: a folder that cannot be written to (read-only, no permission, a full disk)
gives :class:`RunFolderNotWritable` before anything runs.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import sys
from datetime import datetime
from pathlib import Path
from typing import Any

__all__ = ["LOCK_NAME", "RunFolderNotWritable", "RunLock", "RunLockedError", "pid_alive"]

LOCK_NAME = "run.lock"


class RunLockedError(RuntimeError):
    """Another live process writes to this run folder; the message names it."""


class RunFolderNotWritable(OSError):
    """The run folder cannot be written to; the message is one line naming it."""

    def __str__(self) -> str:
        return str(self.strerror)


def pid_alive(pid: int) -> bool:
    """Whether a process ``pid`` runs on this host (a zombie, killed but not yet reaped by
    its parent, is dead: on Linux its state in ``/proc/PID/stat`` is ``Z``)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by someone else
        pass
    except OSError:
        return False
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:  # no /proc (not Linux): os.kill's answer stands; on Linux: gone
        return not Path("/proc/self").exists()
    return stat.rsplit(")", 1)[-1].split()[0] not in ("Z", "X")


class RunLock:
    """The lock of one run folder: ``with RunLock(folder):`` or :meth:`acquire` /
    :meth:`release` (``with`` on a lock already acquired only releases it at the end).
    Not re-entrant: a second acquire, even by the same process, is refused while the
    first holds it."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self.held = False
        self.took_over: dict[str, Any] | None = None  # the stale lock replaced, if any

    def owner(self) -> dict[str, Any] | None:
        """What ``run.lock`` says (``{}`` if unreadable), or None when there is none."""
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError):
            return {}
        return data if isinstance(data, dict) else {}

    def acquire(self) -> RunLock:
        """Take the lock; :class:`RunLockedError` when a live process holds it,
        :class:`RunFolderNotWritable` when the folder cannot be written to."""
        me = {
            "host": socket.gethostname(),
            "pid": os.getpid(),
            "started": datetime.now().isoformat(timespec="seconds"),
            "argv": list(sys.argv),
        }
        for _ in range(5):  # a stale lock removed, then another try
            try:
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                owner = self.owner()
                if owner is None:  # released meanwhile
                    continue
                if not self._stale(owner, me["host"]):
                    raise RunLockedError(self._held_by(owner)) from None
                self._remove_stale(owner)
                continue
            except OSError as err:
                raise RunFolderNotWritable(
                    err.errno,
                    f"run folder '{self.folder}' cannot be written to"
                    f" ({err.strerror or err}); pick another --out",
                ) from None
            try:
                with os.fdopen(fd, "w", encoding="utf-8") as f:
                    json.dump(me, f)
                    f.write("\n")
                    f.flush()
                    os.fsync(f.fileno())
            except OSError as err:
                try:
                    self.path.unlink()
                except OSError:
                    pass
                raise RunFolderNotWritable(
                    err.errno,
                    f"run folder '{self.folder}' cannot be written to"
                    f" ({err.strerror or err}); pick another --out",
                ) from None
            self.held = True
            return self
        raise RunLockedError(f"run folder '{self.folder}': its lock keeps changing hands")

    def _stale(self, owner: dict[str, Any], host: str) -> bool:
        pid = owner.get("pid")
        if owner.get("host") != host or not isinstance(pid, int) or isinstance(pid, bool):
            return False  # another host's, or unreadable: cannot tell, so it holds
        return not pid_alive(pid)

    def _held_by(self, owner: dict[str, Any]) -> str:
        if not owner:
            return (
                f"run folder '{self.folder}' is locked by an unreadable {LOCK_NAME};"
                " remove it if no run writes there"
            )
        who = f"pid {owner.get('pid')} on host {owner.get('host')}"
        if owner.get("host") != socket.gethostname():
            return (
                f"run folder '{self.folder}' is in use by {who} (since {owner.get('started')});"
                f" if that run is dead, remove '{self.path}'"
            )
        return f"run folder '{self.folder}' is in use by {who} (since {owner.get('started')})"

    def _remove_stale(self, owner: dict[str, Any]) -> None:
        """Remove the stale lock, unless another process has replaced it meanwhile."""
        aside = self.folder / f".{LOCK_NAME}.{os.getpid()}.stale"
        try:
            os.replace(self.path, aside)
        except FileNotFoundError:
            return
        try:
            moved = json.loads(aside.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            moved = {}
        if moved != owner:  # another process took it over first: put theirs back
            try:
                os.link(aside, self.path)
            except OSError as err:
                if err.errno != errno.EEXIST:
                    raise
        else:
            self.took_over = owner
        try:
            aside.unlink()
        except OSError:
            pass

    def release(self) -> None:
        """Remove the lock if this object holds it (and it is still this process's)."""
        if not self.held:
            return
        self.held = False
        owner = self.owner()
        if owner and owner.get("pid") == os.getpid() and owner.get("host") == socket.gethostname():
            try:
                self.path.unlink()
            except OSError:
                pass

    def __enter__(self) -> RunLock:
        return self if self.held else self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()
