# Scripted pick-and-insert teacher (workbench.experiments.pick_insert.teacher.PickAndInsert); keys PickInsertConfig.
defaults:
  - schema
  - _self_

name: pick_insert
manipulator: gantry
part: peg
target: hole
