# Primary config of `workbench record`: the schema is workbench.config.Config with every experiment's keys
# (composed by workbench.experiment.config_schema; each key documented where it is declared).
defaults:
  - record_schema
  - cell: gantry
  - demo: pick_insert
  - _self_
  - experiment: pick_insert

hydra:
  run:
    dir: ${claim_dir:${recordings_dir}/${name}/${now:%Y-%m-%d_%H-%M-%S}}  # a new folder: -1, -2, ... if taken
  sweep:
    dir: ${claim_dir:${recordings_dir}/${name}/multirun_${now:%Y-%m-%d_%H-%M-%S}}
    subdir: ${hydra.job.num}
  job:
    chdir: false
