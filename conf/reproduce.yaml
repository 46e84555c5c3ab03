# Primary config of `workbench reproduce`: the schema is workbench.config.ReproduceConfig (documented
# there). Every experiment's protocols end to end: `size=quick` is `make demo`, `size=full` (the
# default) `make reproduce`.
defaults:
  - reproduce_schema
  - override hydra/job_logging: disabled  # no reproduce.log in the working directory
  - _self_

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
