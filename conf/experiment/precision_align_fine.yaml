# @package _global_
# Seed 001's pose alignment (Table I's stage) at the paper's object-space pixel size: the
# precision_align preset on cell=precision_fine (4.8-4.9 µm per pixel), its 14 demonstrations of the
# pose alignment only (Fig. 8a's starts), 3 executions. The attitude controller turns object 2 by
# 0.3 of its image error a step, not all of it: each θ reading's noise (~0.2° at these pixels) would
# otherwise become a rotation of manipulator 3, which swings the cavity's end by ~0.4 mm per degree
# about the stage's axes, ~12 px here, and the alignment never meets its stop threshold ε = 0.3 px
# (README, "The paper's pixel size"). ~9x the time of precision_align's pose alignment per step.
defaults:
  - precision_align
  - override /cell: precision_fine
  - _self_

name: precision_align_fine
precision:
  full_demos: 0
evaluate:
  attitude_gain: 0.3
