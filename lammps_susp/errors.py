"""The package's errors. A user's mistake is one of these; the CLI prints it as one line."""

from __future__ import annotations

from pathlib import Path


class SuspError(Exception):
    """Base class of every error lammps-susp raises on purpose."""


class SceneError(SuspError, ValueError):
    """A scene file or scene value that is missing, unknown or out of range.

    The message names the file, the table and key, the value and what is allowed.
    """


class OutputExistsError(SuspError, FileExistsError):
    """The output folder already holds the results of an earlier run."""


class LammpsRunError(SuspError, RuntimeError):
    """LAMMPS stopped with an error, or the run ended without its results."""


class SetupError(SuspError, RuntimeError):
    """The installation is incomplete (e.g. the plugin library is missing)."""


class UnsafeTextError(SuspError, ValueError):
    """A string that cannot reach LAMMPS as the one word it is meant to be."""


class OutputPathError(SuspError, ValueError):
    """An output folder that cannot be used: LAMMPS cannot name it, or it cannot be made."""


class DamagedOutputError(LammpsRunError):
    """A file of an output folder that is missing, empty, truncated or not what it should be:
    the run or the analysis that needs it cannot complete (exit status 1, as for a run that
    ended without its results). The message names the file and what is wrong with it."""


class OutputWriteError(LammpsRunError):
    """A file of an output folder that could not be written (a full disk, a read-only or
    failing file system): the message names the file and the system's reason. The file's
    earlier content, if any, is left as it was (exit status 1)."""

    path: Path | None = None  #: the file
    reason: str | None = None  #: the system's reason


class RunInterrupted(LammpsRunError):
    """A run stopped by SIGINT or SIGTERM: its outputs are complete up to the step it reached
    and the folder can be resumed (``--resume``). ``signum`` is the signal (the CLI exits
    with 128 + signum: 130 for Ctrl-C, 143 for SIGTERM)."""

    def __init__(self, message: str, signum: int):
        super().__init__(message)
        self.signum = signum
