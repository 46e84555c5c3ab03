# @package _global_
# Seed 001, vision and motion: the sleeve-cavity skill on the precision cell. Demos 0-6 demonstrate
# all nine stages (Fig. 7), demos 7-13 only the pose alignment from more varied starts (Fig. 8a's
# 7 + 7); `workbench learn` fits the actions (SEDS + coupled GMR), `workbench evaluate` executes the
# pose alignment by Algorithm 2 (Table I, Fig. 9), `workbench report` writes Fig. 8 and Table I.
defaults:
  - override /cell: precision_oblique  # the mid view 10° down, as Fig. 1 (README, "The oblique mid view"); cell=precision: level
  - override /demo: precision

name: precision_align
cell:
  manipulators:  # the stages eq. 13 commands (m1: the sleeve, m2: the needle) far stiffer than its
    # Λ = 10 mN/µm, as the paper's and the insertion study's: 200 mN/µm, so 100 mN deflects them half
    # their 1 µm resolution. At the cell's 10 mN/µm a contact force f deflected them f/10 µm, the encoders read
    # that as position and eq. 13's absolute command from it moved on by 1 µm a step (README, the
    # precision_align "Measured"); the z carriages heavy enough for that spring at dt 1 ms (√(k/m)·dt = 0.63)
    m1:
      axes:
        x: {stiffness: 2.0e5}
        y: {stiffness: 2.0e5}
        z: {stiffness: 2.0e5, mass: 0.5}
    m2:
      axes:
        x: {stiffness: 2.0e5}
        y: {stiffness: 2.0e5}
        z: {stiffness: 2.0e5, mass: 0.5}
demos: 14
physics:  # the released sleeve in its cavity keeps ~85 contact points in the solver, 2-5x a step's cost: welded where it
  rest: {after: 0.2}  # lies once still for 0.2 s, woken by anything near (README, "Parts at rest")
record:
  rates: {state: 50.0, wrench: 250.0}
