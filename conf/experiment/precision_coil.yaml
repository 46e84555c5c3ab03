# @package _global_
# Seed 001, section VII.C: the coil-cylinder skill on the precision cell. Object 1 is a copper coil
# (OD 7.3 mm, height 3.6 mm) in gripper 1, object 2 a magnet cylinder fixed on a bracket with a
# cantilever above it (50 µm clearance fit). The teacher brings the coil down beside the bracket
# first, then in between the cantilever and the cylinder, then inserts (4 demonstrations). The
# microscopes zoom out (the paper's 0.7x end: wide field, deep focus).
defaults:
  - override /cell: precision
  - override /demo: precision

name: precision_coil
demos: 4
record:
  rates: {state: 50.0, wrench: 250.0}
precision:
  task: coil_cylinder
  full_demos: 4
  start_offset: [-8.0, -8.0]
  start_xy: 0.8
  start_gap: [4.0, 5.0]
  target_gap: 2.5
  approach: descend_first
  max_step: 0.6
  insert_step: 0.15
  max_steps: 120
cell:
  manipulators:
    m2:
      base: [20.0, 20.0, 90.0]  # the glue needle's manipulator out of the way
    m1:
      gripper: {stroke: 4.2, palm_size: [8.0, 8.0, 1.0], finger_size: [1.6, 0.8, 1.6], grip_force: 800.0}
  fixtures:
    holder: {parts: [], clamped: false}
  cameras:
    side: {fov_y: 14.0, blur_per_mm: 0.2, depth_of_field: 4.0}
    mid: {fov_y: 14.0, blur_per_mm: 0.2, depth_of_field: 4.0}
    up: {fov_y: 16.0, blur_per_mm: 0.2, depth_of_field: 4.0}
  parts:
    sleeve: null
    cavity: null
    needle: null
    bracket:
      kind: block
      size: [14.0, 14.0, 2.0]
      support: m3/palm
      color: [0.82, 0.82, 0.84, 1.0]  # bright anodised: the dark parts stand out
    magnet:  # object 2
      kind: peg
      shape: cylinder
      radius: 2.0
      length: 3.4
      chamfer: 0.1
      mass: 0.0
      support: bracket
      color: [0.3, 0.3, 0.34, 1.0]
    post:  # diagonally behind the cylinder: beside it in both views
      kind: block
      size: [2.0, 2.0, 10.9]
      support: bracket
      position: [5.0, 5.0]
      color: [0.82, 0.82, 0.84, 1.0]  # bright anodised: the dark parts stand out
    cantilever:  # from the post over the cylinder, 7.5 mm above its top
      kind: block
      size: [9.0, 3.0, 1.5]
      support: post
      position: [-3.0, -3.0]
      yaw: 45.0
      color: [0.82, 0.82, 0.84, 1.0]  # bright anodised: the dark parts stand out
    coil:  # object 1: a ring over the cylinder with 50 µm diametral clearance
      kind: hole
      radius: 2.0
      clearance: 0.05
      depth: 3.6
      wall: 1.625  # outer diameter 7.3 mm
      chamfer: 0.0
      segments: 24
      mass: 0.002
      held_by: m1
      color: [0.55, 0.35, 0.2, 1.0]
  dispensers:
    glue: null
