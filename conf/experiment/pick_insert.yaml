# @package _global_
# The default experiment: scripted pick-and-insert demonstrations in the gantry cell.
defaults:
  - override /cell: gantry
  - override /demo: pick_insert

name: pick_insert
demos: 3
