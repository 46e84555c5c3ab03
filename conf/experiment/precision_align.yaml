# @package _global_
# Seed 001, vision and motion: the sleeve-cavity skill on the precision cell. Demos 0-6 demonstrate
# all nine stages (Fig. 7), demos 7-13 only the pose alignment from more varied starts (Fig. 8a's
# 7 + 7); `workbench learn` fits the actions (SEDS + coupled GMR), `workbench evaluate` executes the
# pose alignment by Algorithm 2 (Table I, Fig. 9), `workbench report` writes Fig. 8 and Table I.
defaults:
  - override /cell: precision
  - override /demo: precision

name: precision_align
demos: 14
record:
  rates: {state: 50.0, wrench: 250.0}
