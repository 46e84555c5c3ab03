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


class RecordingExists(RecordingError):
    """A recording file (or run.json) to be created exists: recordings are never written over."""


class DamagedChunk(RecordingError):
    """A chunk of a recording cannot be read (its bytes were damaged): names the file, the chunk's
    byte offset, why, and the topics and sim-time range (s) the summary's chunk index says it held."""

    def __init__(self, path, offset: int, reason: str, topics: tuple[str, ...] = (), start: float = 0.0,
                 end: float = 0.0):
        held = (f"; it held {', '.join(topics)} from {start:.3f} s to {end:.3f} s of sim time" if topics
                else f"; it spanned {start:.3f} s to {end:.3f} s of sim time")
        super().__init__(f"{path}: the chunk at byte {offset} is damaged ({reason}){held}. "
                         f"Recording.open(path, skip_damaged=True) reads every other chunk; "
                         f"`workbench recover {path}` writes a copy without it")
        self.path, self.offset, self.reason = str(path), offset, reason
        self.topics, self.start, self.end = tuple(topics), start, end

    def __reduce__(self):
        return type(self), (self.path, self.offset, self.reason, self.topics, self.start, self.end)


class DemoFailed(RuntimeError):
    """A teacher could not finish its demonstration (the demo is recorded with outcome failed)."""
