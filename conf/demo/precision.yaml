# Seed 001's demonstrations by Algorithm 1 (stepping mode, selective attention) on the precision
# cell; the teacher's settings are the experiment's `precision` node (workbench.experiments.precision.config.PrecisionDemoConfig).
defaults:
  - schema
  - _self_

name: precision
