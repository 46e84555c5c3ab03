# @package _global_
# Seed 001's pose alignment (Table I's stage) at the paper's object-space pixel size: the
# precision_align preset on cell=precision_fine (4.8-4.9 µm per pixel), its 14 demonstrations of the
# pose alignment only (Fig. 8a's starts), 3 executions. The stop threshold keeps its size at the
# object: precision_align's ε = 0.3 px of 24 µm is 7 µm, 1.5 px here. At 0.3 px (1.4 µm, about the
# stages' 1 µm resolution) the alignment stops only by chance amid the features' µm-sized noise
# (README, "The paper's pixel size"). ~5-10x the time of precision_align's pose alignment.
defaults:
  - precision_align
  - override /cell: precision_fine
  - _self_

name: precision_align_fine
precision:
  full_demos: 0
evaluate:
  stop_threshold: 1.5
