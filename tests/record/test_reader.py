"""The reader (Recording): lazy decoding, missing topics and files named."""

import pytest

from tests.helpers import run_demos as _demos
from workbench.errors import RecordingError
from workbench.record.reader import Recording


def test_reader_decodes_only_the_topic_asked_for(recorded_run):
    from workbench.record import Recording as Lazy

    assert Lazy is Recording
    with Recording.open(_demos(recorded_run)[0]) as rec:
        tf = rec.table("/tf")
        assert len(tf) == rec.topics["/tf"].count
        schemas = {s.id: s.name for s in rec._summary.schemas.values()}
        assert [schemas[i] for i in rec._decoders] == ["foxglove.FrameTransforms"]
        frames = list(rec.frames("overview"))
        assert len(frames) == rec.topics["/camera/overview/image"].count and frames[0][1][:2] == b"\xff\xd8"


def test_reader_reports_missing_topics_and_files(recorded_run, tmp_path):
    with Recording.open(_demos(recorded_run)[0]) as rec:
        with pytest.raises(RecordingError, match="no topic '/nope'"):
            rec.table("/nope")
    with pytest.raises(RecordingError, match="no such recording"):
        Recording.open(tmp_path / "missing.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file")
    with pytest.raises(RecordingError, match="junk.mcap"):
        Recording.open(junk)
