# Primary config of `workbench learn` and `workbench evaluate`: the schema is
# workbench.config.StageConfig (documented there). A run's recorded learn/evaluate settings apply;
# explicit learn.* / evaluate.* overrides on the command line win.
defaults:
  - stage_schema
  - override hydra/job_logging: disabled  # no learn.log / evaluate.log in the working directory
  - _self_

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
