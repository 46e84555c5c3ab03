"""The Rerun live view of a teleoperation session: each demonstration's stream goes to its .rrd and
to a gRPC URL, either a running viewer's (``teleop.live=connect``) or a server this process hosts
for the session, with the web viewer beside it (``teleop.live=serve``: open the printed URL)."""

from __future__ import annotations

import socket
from urllib.parse import quote

import rerun as rr

from workbench.errors import ConfigError

MODES = ("serve", "connect", "off")


class LiveView:
    def __init__(self, teleop):
        if teleop.live not in MODES:
            raise ConfigError("teleop.live", f"got {teleop.live!r}, expected one of {', '.join(MODES)}")
        self.mode, self.url, self.page, self._server = teleop.live, "", "", None
        if self.mode == "connect":
            self.url = teleop.connect_url
        elif self.mode == "serve":  # the server lives as long as its (empty) stream: the whole session
            _check_free(teleop.grpc_port, "teleop.grpc_port", "a Rerun viewer? teleop.live=connect streams to it")
            _check_free(teleop.web_port, "teleop.web_port", "set another port")
            self._server = rr.RecordingStream("assembly-workbench", recording_id="teleop-live")
            self.url = rr.serve_grpc(grpc_port=teleop.grpc_port, recording=self._server)
            rr.serve_web_viewer(web_port=teleop.web_port, open_browser=False, connect_to=self.url)
            self.page = f"http://localhost:{teleop.web_port}/?url={quote(self.url, safe='')}"

    def describe(self) -> str:
        if self.mode == "serve":
            return f"live: open {self.page} (web viewer), or `rerun {self.url}`"
        if self.mode == "connect":
            return f"live: streaming to the viewer at {self.url}"
        return "live: off (teleop.live=off)"

    def close(self) -> None:
        if self._server is not None:
            self._server.disconnect()
            self._server = None


def _check_free(port: int, key: str, hint: str) -> None:
    """Rerun's servers only log a failure to bind; say it before the session starts."""
    with socket.socket() as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a closed server's TIME_WAIT is no user
        try:
            probe.bind(("0.0.0.0", port))
        except OSError:
            raise ConfigError(key, f"port {port} is in use ({hint})") from None
