# A person's demonstrations on the modular cell (`workbench teleop cell=modular`): recorded as AMP
# demonstrations (demo.name amp), so `workbench learn` fits the skills' HMMs from them.
defaults:
  - schema
  - _self_

name: amp
