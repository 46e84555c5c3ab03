# Default cell: a 4-axis gantry (x, y, z, rz) with a wrist F/T sensor and a parallel gripper,
# a peg and a block with a 0.1 mm clearance hole, an overview and a close-up camera, two lights. Units: mm, deg, kg.
defaults:
  - schema
  - _self_

name: gantry
table_size: [400.0, 400.0, 10.0]
manipulators:
  gantry:
    base: [0.0, 0.0, 150.0]
    axes:
      x: {type: prismatic, axis: [1, 0, 0], limits: [-150, 150], max_velocity: 150, max_acceleration: 1500,
          mass: 2.0, size: [60, 40, 20], stiffness: 4.0e4}
      y: {type: prismatic, axis: [0, 1, 0], limits: [-150, 150], max_velocity: 150, max_acceleration: 1500,
          mass: 1.0, size: [30, 30, 20], stiffness: 4.0e4}
      z: {type: prismatic, axis: [0, 0, 1], limits: [-140, 0], max_velocity: 80, max_acceleration: 1000,
          mass: 0.5, size: [16, 16, 40], stiffness: 2.0e4}
      rz: {type: revolute, axis: [0, 0, 1], limits: [-180, 180], max_velocity: 90, max_acceleration: 360,
           resolution: 0.001, mass: 0.2, size: [24, 24, 10], stiffness: 2.0e6}
    ft_sensor:
      name: wrist
      filter: {order: 2, cutoff_hz: 30.0}
    gripper:
      name: gripper
      stroke: 8.0
      finger_size: [6.0, 4.0, 20.0]
      palm_size: [30.0, 30.0, 8.0]
      grip_force: 5000.0
cameras:
  overview:
    width: 320
    height: 240
    fov_y: 40.0
    position: [260.0, -260.0, 220.0]
    target: [0.0, 0.0, 20.0]
    rate: 10.0
  closeup:  # oblique view of the hole, below the gantry's carriages
    width: 240
    height: 240
    fov_y: 30.0
    position: [60.0, -70.0, 90.0]
    target: [60.0, 20.0, 15.0]
    rate: 10.0
    encoding: png
lights:
  key: {direction: [0.4, -0.6, 1.0], intensity: 0.8}
  fill: {direction: [-0.6, 0.3, 0.8], intensity: 0.4}
parts:
  peg:
    kind: peg
    shape: cylinder
    radius: 4.0
    length: 40.0
    mass: 0.02
    position: [-60.0, -30.0]
    color: [0.85, 0.55, 0.2, 1.0]
  hole:
    kind: hole
    radius: ${..peg.radius}
    clearance: 0.1
    depth: 20.0
    wall: 10.0
    chamfer: 0.5
    segments: 24
    position: [60.0, 20.0]
