"""One run per directory: an exclusive lock on ``.lock``, released by the OS even when the process is killed."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
from typing import IO

from riskwarn_env.validation import ConfigError

__all__ = ["LOCK_FILE", "DirectoryLock"]

LOCK_FILE = ".lock"


class DirectoryLock:
    """An exclusive, non-blocking ``flock`` on ``directory/.lock`` holding the owner's pid.

    Taking it creates the directory if needed; a directory already locked by a live process raises
    :class:`ConfigError` naming the holder's pid.
    """

    def __init__(self, directory: str | Path, command: str = "riskwarn evaluate") -> None:
        self.directory = Path(directory)
        self.command = command
        self._file: IO[str] | None = self._acquire()

    def _acquire(self) -> IO[str]:
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            lock = (self.directory / LOCK_FILE).open("a+")
        except OSError as err:
            raise ConfigError(f"cannot write to {str(self.directory)!r}: {err.strerror or err}") from None
        try:
            fcntl.flock(lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.seek(0)
            holder = lock.read().strip() or "another process"
            lock.close()
            raise ConfigError(
                f"{str(self.directory)!r} is in use by a running {self.command} ({holder}); "
                "wait for it or choose another --out"
            ) from None
        try:
            lock.seek(0)
            lock.truncate()
            lock.write(f"pid {os.getpid()}\n")
            lock.flush()
        except OSError:  # a full disk: the lock holds all the same, only the holder's pid is not written
            pass
        return lock

    def release(self) -> None:
        """Release the lock (idempotent)."""
        if self._file is not None:
            self._file.close()
            self._file = None
