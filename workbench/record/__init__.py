"""Recording: the topic table, MCAP and Rerun sinks, the recorder, the reader, recovery."""
