# Primary config of `workbench export`: the schema is workbench.config.ExportConfig (documented there).
defaults:
  - export_schema
  - override hydra/job_logging: disabled  # no export.log in the working directory
  - _self_

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
