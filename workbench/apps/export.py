"""`workbench export [RUN] [format=parquet]`: a run's (or sweep's) demonstrations as columnar files."""

from __future__ import annotations

from pathlib import Path

from workbench.apps import hydra_app
from workbench.errors import ConfigError
from workbench.experiment import register_configs
from workbench.record.dataset import Dataset
from workbench.record.export import export_parquet
from workbench.record.rundir import RunDir

register_configs()
FORMATS = ("parquet",)


@hydra_app("export")
def main(cfg) -> None:
    if cfg.format not in FORMATS:
        raise ConfigError("format", f"got {cfg.format!r}, expected one of {', '.join(FORMATS)}")
    run = RunDir.find(cfg.run, cfg.recordings_dir, cfg.name)
    dataset = Dataset(run.path)
    out = Path(cfg.export_dir) if cfg.export_dir else run.path / "export"
    frames = export_parquet(dataset, out)
    print(f"exported {len(dataset)} demonstrations of {run.path}:\n  {frames}\n  {out / 'outcomes.parquet'}")


if __name__ == "__main__":
    main()
