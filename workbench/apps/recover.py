"""`workbench recover FILE`: rebuild `<stem>.recovered.mcap` and `.rrd` from a killed recording."""

from __future__ import annotations

from pathlib import Path


from workbench.apps import hydra_app
from workbench.experiment import register_configs
from workbench.record.recover import recover

register_configs()


@hydra_app("file")
def main(cfg) -> None:
    result = recover(Path(cfg.file))
    state = f"damaged tail dropped ({result.damaged})" if result.damaged else "the input was complete"
    print(f"recovered {result.messages} messages: {state}")
    print(f"  {result.mcap}\n  {result.rrd}")


if __name__ == "__main__":
    main()
