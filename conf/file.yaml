# Config of the verbs that take one recording: `workbench view FILE`, `workbench recover FILE`.
defaults:
  - file_schema
  - override hydra/job_logging: disabled  # no <verb>.log beside the user's files
  - _self_

hydra:
  run:
    dir: .
  output_subdir: null
  job:
    chdir: false
