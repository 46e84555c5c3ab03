"""Errors that name what was wrong and where."""


class WorkbenchError(Exception):
    """Something the user gave is wrong (a config value, a file, a script): a `workbench` command
    prints the message, without a traceback, and exits 2 (``WORKBENCH_DEBUG=1`` shows the traceback)."""


class ConfigError(WorkbenchError, ValueError):
    """A config value is missing, malformed or unknown; the message starts with its full key."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key, self.message = key, message

    def __reduce__(self):  # raised in a worker process, it comes back whole
        return type(self), (self.key, self.message)


class RecordingError(WorkbenchError, ValueError):
    """A recording file is missing, unreadable or lacks what was asked for."""


class DemoFailed(RuntimeError):
    """A teacher could not finish its demonstration (the demo is recorded with outcome failed)."""
