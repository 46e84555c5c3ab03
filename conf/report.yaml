# Primary config of `workbench report`: the schema is workbench.config.ReportConfig (documented there).
defaults:
  - report_schema
  - _self_

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
