# Primary config of `workbench record`: the schema is workbench.config.Config (documented there).
defaults:
  - record_schema
  - cell: gantry
  - demo: pick_insert
  - _self_
  - experiment: pick_insert

hydra:
  run:
    dir: ${out_dir}/${name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: ${out_dir}/${name}/multirun_${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
