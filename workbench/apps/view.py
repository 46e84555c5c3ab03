"""`workbench view FILE`: open a recording in the Rerun viewer (web=true serves the web viewer)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path


from workbench.apps import hydra_app
from workbench.errors import RecordingError
from workbench.experiment import register_configs

register_configs()


def viewer_command(path: Path, web: bool) -> list[str]:
    if not path.exists():
        raise RecordingError(f"{path}: no such recording")
    if path.suffix not in (".rrd", ".mcap"):
        raise RecordingError(f"{path}: expected a .rrd or .mcap file")
    rerun = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    return [rerun, *(["--serve-web"] if web else []), str(path)]  # serve-web: host it, open no browser


@hydra_app("file")
def main(cfg) -> None:
    cmd = viewer_command(Path(cfg.file), cfg.web)
    if not cfg.web and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        print("no display here: use `workbench view FILE web=true` and open the printed address,\n"
              f"or copy the file to a machine with a display and run `rerun {cfg.file}`", file=sys.stderr)
        raise SystemExit(2)
    raise SystemExit(subprocess.call(cmd))


if __name__ == "__main__":
    main()
