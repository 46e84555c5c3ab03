"""`workbench recover FILE`: rebuild `<stem>.recovered.mcap` and `.rrd` from a killed recording."""

from __future__ import annotations

from pathlib import Path

import hydra

from workbench.apps import CONF_DIR
from workbench.experiment import register_configs
from workbench.record.recover import recover

register_configs()


@hydra.main(config_path=CONF_DIR, config_name="file", version_base="1.3")
def main(cfg) -> None:
    result = recover(Path(cfg.file))
    state = f"damaged tail dropped ({result.damaged})" if result.damaged else "the input was complete"
    print(f"recovered {result.messages} messages: {state}")
    print(f"  {result.mcap}\n  {result.rrd}")


if __name__ == "__main__":
    main()
