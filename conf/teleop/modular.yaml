# @package _global_
# The modular cell's teach pendant (seed 000): mm-scale jogs; every operation is an AMP instruction.
name: teleop_modular
teleop:
  steps_mm: [0.01, 0.1, 1.0, 10.0]
  steps_deg: [0.1, 1.0, 5.0, 15.0]
  step: 2
  settle: 0.0
  force_limit: 10.0
  part: target
