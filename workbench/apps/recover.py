"""`workbench recover FILE`: rebuild `<stem>.recovered.mcap` and `.rrd` from a killed or damaged
recording, and say what was lost (``workbench.record.recover.recover``)."""

from __future__ import annotations

from pathlib import Path


from workbench.apps import hydra_app
from workbench.experiment import register_configs
from workbench.record.recover import recover

register_configs()


@hydra_app("file")
def main(cfg) -> None:
    result = recover(Path(cfg.file))
    if not result.damaged:
        print(f"recovered {result.messages} messages: the input was complete")
    else:
        print(f"recovered {result.messages} messages; damaged: {result.damaged}")
        print("lost:" if result.lost else "lost: no chunk of the file was damaged (what the writer had not "
                                          "written yet when it stopped is not counted)")
        for lost in result.lost:
            print(f"  {lost}")
    print(f"  {result.mcap}" + (f"\n  {result.rrd}" if result.rrd else ""))


if __name__ == "__main__":
    main()
