# Scripted pick-and-insert teacher (workbench.demo.scripted.PickAndInsert); schema DemoConfig.
defaults:
  - schema
  - _self_

name: pick_insert
manipulator: gantry
part: peg
target: hole
