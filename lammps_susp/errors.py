"""The package's errors. A user's mistake is one of these; the CLI prints it as one line."""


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
