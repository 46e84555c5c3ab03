"""Algorithm 1's bookkeeping: the attention log opens and closes skill segments (/demo/attention,
/demo/segment, /demo/state)."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.experiments.precision.attention import AttentionLog, Stage


def test_attention_log_opens_and_closes_segments():
    sent, clock = [], iter(np.arange(0.0, 10.0, 0.5))
    log = AttentionLog(lambda topic, payload: sent.append((topic, payload)), lambda: next(clock))
    log.attend(Stage("align", ("Ip1", "Id1", "Ip2", "Id2"), ("m1", "m3"), ("sleeve", "cavity")))
    log.state({"Ip1": [1, 2, 3, 4], "Id1": [90, 90], "Ip2": [5, 6, 7, 8], "Id2": [89, 91], "m": [0, 0, 0]})
    with pytest.raises(ValueError, match="unchanged"):
        log.attend(Stage("align again", ("Ip1", "Id1", "Ip2", "Id2"), ("m1",)))
    log.attend(Stage("insert", ("m", "f"), ("m1",)))
    with pytest.raises(ValueError, match="no value for attended"):
        log.state({"m": [0, 0, 0]})
    log.close()
    topics = [t for t, _ in sent]
    assert topics == ["/demo/attention", "/demo/segment", "/demo/state", "/demo/segment", "/demo/attention",
                      "/demo/segment", "/demo/segment"]
    state = sent[2][1]
    assert state["segment"] == 0 and state["t"] == 0 and "m" not in state  # only attended variables
    closes = [p for t, p in sent if t == "/demo/segment" and p["event"] == "close"]
    assert [c["steps"] for c in closes] == [1, 0] and closes[0]["action_class"] == "image_feature_guided"
