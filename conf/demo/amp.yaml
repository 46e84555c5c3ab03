# AMP demonstrations (seed 000): scripted teachers write each part's script, the executor runs it.
# The parts and the teach-pendant positions are the experiment's `amp` node (workbench.experiments.amp_hmm.config.AmpDemoConfig).
defaults:
  - schema
  - _self_

name: amp
