# Seed 000's modular assembly cell (Fig. 1): MJRM (translational stage, vertical lift, three
# rotational stages) with a side-reaching gripper; AEMM (vertical axis, rotation axis, gripper);
# CAM (two horizontal axes carrying an upward and a downward camera with upper and lower light
# sources: target and basal part on one image plane); 3-DOF MAM (X, Y, θz) with the force sensor
# and the clamping fixture; a screwdriver (IO); a part tray with its camera; an obstacle column
# between tray and assembly area. Axis numbers as in Table 1. Units: mm, deg, kg.
# The parts `target` (in the tray) and `basal` (on the MAM) are reshaped per part by the teacher.
defaults:
  - schema
  - _self_

name: modular
table_size: [800.0, 500.0, 10.0]
manipulators:
  mjrm:
    base: [-60.0, 160.0, 420.0]
    axes:
      x: {type: prismatic, axis: [1, 0, 0], limits: [-260, 260], max_velocity: 400, max_acceleration: 3000,
          mass: 3.0, size: [60, 60, 30], stiffness: 4.0e4}
      z: {type: prismatic, axis: [0, 0, 1], limits: [-380, 0], max_velocity: 300, max_acceleration: 3000,
          mass: 1.5, size: [30, 30, 60], stiffness: 4.0e4}
      r1: {type: revolute, axis: [0, 0, 1], offset: [0, 0, -40], limits: [-170, 170], max_velocity: 180,
           max_acceleration: 1200, mass: 0.8, size: [40, 24, 16], stiffness: 4.0e7}
      r2: {type: revolute, axis: [0, 0, 1], offset: [120, 0, 0], limits: [-160, 160], max_velocity: 180,
           max_acceleration: 1200, mass: 0.5, size: [40, 20, 14], stiffness: 2.0e7}
      r3: {type: revolute, axis: [0, 0, 1], offset: [120, 0, 0], limits: [-360, 360], max_velocity: 270,
           max_acceleration: 1800, mass: 0.2, size: [6, 6, 12], stiffness: 4.0e6}
    gripper:
      name: mjrm_gripper
      color: [0.06, 0.06, 0.07, 1.0]
      stroke: 10.0
      palm_size: [30.0, 14.0, 6.0]
      palm_offset: [30.0, 0.0, 0.0]  # the palm sits beside the part: the AEMM can take its top
      finger_size: [3.0, 3.0, 18.0]  # gripping 9 mm below the top, they end flush with it
      grip_force: 5000.0
  aemm:
    base: [150.0, 0.0, 330.0]
    axes:
      z: {type: prismatic, axis: [0, 0, 1], limits: [-240, 0], max_velocity: 120, max_acceleration: 1200,
          resolution: 0.001, mass: 1.0, size: [30, 30, 40], stiffness: 4.0e4, color: [0.1, 0.1, 0.12, 1.0]}
      rz: {type: revolute, axis: [0, 0, 1], limits: [-180, 180], home: 90, max_velocity: 90,
           max_acceleration: 360, mass: 0.2, size: [22, 22, 10], stiffness: 1.0e6, color: [0.1, 0.1, 0.12, 1.0]}
    gripper:
      name: aemm_gripper
      color: [0.06, 0.06, 0.07, 1.0]  # black anodized: the parts it holds stand out in the CAM image
      stroke: 8.5  # open, its fingers stay clear of the MJRM's palm during a handover
      palm_size: [14.0, 14.0, 6.0]
      finger_size: [3.0, 3.0, 14.0]
      grip_force: 5000.0
  cam:
    base: [150.0, -240.0, 110.0]
    axes:
      y: {type: prismatic, axis: [0, 1, 0], limits: [0, 240], max_velocity: 150, max_acceleration: 1500,
          mass: 1.0, size: [40, 40, 10], stiffness: 4.0e4}
      x: {type: prismatic, axis: [1, 0, 0], limits: [-20, 20], max_velocity: 50, max_acceleration: 500,
          mass: 0.3, size: [6, 6, 4], stiffness: 4.0e4}
  mam:
    base: [150.0, 0.0, 0.0]
    base_rpy: [180.0, 0.0, 0.0]  # stands up from the table; axis directions below are in its flipped frame
    axes:
      x: {type: prismatic, axis: [1, 0, 0], offset: [0, 0, -10], limits: [-10, 10], max_velocity: 20,
          max_acceleration: 200, resolution: 0.0001, mass: 1.0, size: [90, 90, 20], stiffness: 8.0e4}
      y: {type: prismatic, axis: [0, -1, 0], offset: [0, 0, -20], limits: [-10, 10], max_velocity: 20,
          max_acceleration: 200, resolution: 0.0001, mass: 0.8, size: [80, 80, 20], stiffness: 8.0e4}
      rz: {type: revolute, axis: [0, 0, -1], offset: [0, 0, -20], limits: [-20, 20], max_velocity: 20,
           max_acceleration: 200, resolution: 0.001, mass: 0.5, size: [70, 70, 10], stiffness: 2.0e7}
    ft_sensor:
      name: mam
      flange_size: [60.0, 60.0, 8.0]
      filter: {order: 2, cutoff_hz: 30.0}
fixtures:
  fixture: {link: mam/palm, parts: [basal]}
switches: [screwdriver]
cameras:
  overview:
    width: 320
    height: 240
    fov_y: 40.0
    position: [560.0, -700.0, 620.0]
    target: [-30.0, 0.0, 170.0]
    rate: 5.0
    lights: [room]
  tray:  # looks straight down at the tray: part poses by template matching
    width: 320
    height: 240
    fov_y: 24.0
    position: [-260.0, 0.0, 320.0]
    target: [-260.0, 0.0, 0.0]
    up: [0.0, 1.0, 0.0]
    near: 50.0
    rate: 2.0
    encoding: png
    lights: [room]
  cam_upper:  # through the CAM's prism: the target part from below, mirrored onto the image plane
    width: 200
    height: 200
    fov_y: 50.0
    position: [0.0, 0.0, 3.0]
    target: [0.0, 0.0, 100.0]
    up: [0.0, 1.0, 0.0]
    near: 2.0
    far: 300.0
    rate: 2.0
    encoding: png
    mount: cam/x
    lights: [upper]
    mirror: true
  cam_lower:  # the basal part from above, on the same image plane
    width: 200
    height: 200
    fov_y: 50.0
    position: [0.0, 0.0, -3.0]
    target: [0.0, 0.0, -100.0]
    up: [0.0, 1.0, 0.0]
    near: 2.0
    far: 300.0
    rate: 2.0
    encoding: png
    mount: cam/x
    lights: [lower]
lights:
  room: {direction: [0.3, -0.5, 1.0], intensity: 1.0}
  upper: {direction: [0.2, 0.3, -1.0], intensity: 0.0}  # lights the target part from below
  lower: {direction: [0.2, 0.3, 1.0], intensity: 0.0}  # lights the basal part from above
parts:
  tray:
    kind: block
    size: [140.0, 90.0, 12.0]
    position: [-260.0, 0.0]
    color: [0.3, 0.3, 0.32, 1.0]
  column:  # an obstacle between the tray and the assembly area: the MJRM passes above it
    kind: block
    size: [40.0, 80.0, 160.0]
    position: [-50.0, 0.0]
    color: [0.6, 0.5, 0.4, 1.0]
  target:
    kind: peg
    shape: cylinder
    radius: 4.0
    length: 30.0
    mass: 0.01
    support: tray
    position: [0.0, 0.0]
    color: [0.85, 0.7, 0.3, 1.0]
  basal:
    kind: hole
    radius: ${..target.radius}
    clearance: 0.1
    depth: 12.0
    wall: 6.0
    chamfer: 0.4
    segments: 24
    mass: 0.05
    support: mam/palm
    position: [0.0, 0.0]
amp:
  robot: mjrm
  axes: {1: mam/x, 2: mam/y, 3: mam/rz, 4: cam/y, 5: aemm/z, 6: aemm/rz, 7: cam/x}
  io: {manipulator: mjrm, aemm: aemm, fixture: fixture, screwdriver: screwdriver}
  lights: {upper: upper, lower: lower}
  cameras: {tray: tray, upper: cam_upper, lower: cam_lower}
  force_sensor: mam
