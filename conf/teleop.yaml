# Primary config of `workbench teleop`: the schema is workbench.config.Config (documented there);
# the console's own settings are the `teleop` node (workbench.config.TeleopConfig), per cell in
# conf/teleop/<cell>.yaml, which also names the experiment (teleop_<cell>). `cell=precision` records
# seed 001 demonstrations (Algorithm 1: stepping mode, selective attention), `cell=modular` seed
# 000's (a teach pendant writing AMP instructions).
defaults:
  - record_schema
  - cell: precision
  - demo: teleop_${cell}
  - teleop: ${cell}
  - _self_

demos: 1  # unused: the operator starts and finishes demonstrations
record:
  rates: {state: 50.0, wrench: 250.0}

hydra:
  run:
    dir: ${claim_dir:${recordings_dir}/${name}/${now:%Y-%m-%d_%H-%M-%S}}  # a new folder: -1, -2, ... if taken
  job:
    chdir: false
