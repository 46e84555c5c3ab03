"""The live view (Rerun gRPC server + web viewer): a serve port in use is named at start (the live
stream itself is in tests/e2e/test_teleop.py)."""

from __future__ import annotations

import socket

import pytest

from tests.helpers import teleop_config
from workbench.errors import ConfigError
from workbench.teleop.live import LiveView


def test_live_view_names_a_port_in_use(tmp_path):
    with socket.socket() as taken:
        taken.bind(("0.0.0.0", 0))
        taken.listen()
        port = taken.getsockname()[1]
        cfg = teleop_config(tmp_path, "teleop.live=serve", f"teleop.grpc_port={port}")
        with pytest.raises(ConfigError, match=rf"teleop.grpc_port: port {port} is in use \(a Rerun viewer\?"):
            LiveView(cfg.teleop)
