"""Recording: the topic table, MCAP and Rerun sinks, the recorder, the reader, recovery.

``from workbench.record import Recording`` (and ``Dataset``) works; the reader is imported only when
asked for, so the writer process (which imports this package) stays light.
"""


def __getattr__(name: str):
    if name == "Recording":
        from workbench.record.reader import Recording  # deferred: keeps the writer process's imports light

        return Recording
    if name == "Dataset":
        from workbench.record.dataset import Dataset  # deferred, as the reader

        return Dataset
    raise AttributeError(name)
