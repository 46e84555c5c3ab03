# Primary config of `workbench report`: the schema is workbench.config.ReportConfig (documented there).
defaults:
  - report_schema
  - override hydra/job_logging: disabled  # no report.log in the working directory
  - _self_

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
