# A person's demonstrations on the precision cell (`workbench teleop cell=precision`): recorded as
# seed 001's (demo.name precision), so `workbench learn` fits the skill's actions from them.
defaults:
  - schema
  - _self_

name: precision
