"""The Rerun live view of a teleoperation session: each demonstration's stream goes to its .rrd and
to a gRPC URL, either a running viewer's (``teleop.live=connect``) or a server this process hosts
for the session, with the web viewer beside it (``teleop.live=serve``: open the printed URL)."""

from __future__ import annotations

from urllib.parse import quote

import rerun as rr

from ..errors import ConfigError

MODES = ("serve", "connect", "off")


class LiveView:
    def __init__(self, teleop):
        if teleop.live not in MODES:
            raise ConfigError("teleop.live", f"got {teleop.live!r}, expected one of {', '.join(MODES)}")
        self.mode, self.url, self.page, self._server = teleop.live, "", "", None
        if self.mode == "connect":
            self.url = teleop.connect_url
        elif self.mode == "serve":  # the server lives as long as its (empty) stream: the whole session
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
