"""Seed 001's action classes: which class an attention set selects."""

from __future__ import annotations

import pytest

from workbench.experiments.precision.actions import action_class


def test_action_classes_follow_the_attention_set():
    assert action_class(["Ip1", "Id1", "Ip2", "Id2"]) == "image_feature_guided"
    assert action_class(["Ip1", "Id2"]) == "image_feature_guided"
    assert action_class(["m", "f"]) == "force_constrained"
    assert action_class(["grip"]) == "grip"
    assert action_class(["glue"]) == "glue"
    for invalid in (["m"], ["Ip1", "m"], ["grip", "glue"], ["Ip1", "Ip2"]):
        with pytest.raises(ValueError, match="selects no action class"):
            action_class(invalid)
    with pytest.raises(ValueError, match="unknown variables"):
        action_class(["torque"])
