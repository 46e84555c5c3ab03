# Seed 001's precision assembly robot (Fig. 1, section VII.A): three microscopic cameras (mid, side
# and up views; narrow field of view, each on a focus stage, depth of field by defocus blur) in
# front of diffuse backlights, manipulators 1 and 2 (three orthogonal translational axes, 1 µm),
# manipulator 3 (vertical lift + rotations about x, y, z; 1 µm, 0.001°, 0.02°) with the force
# sensor (Butterworth-filtered) at its wrist. Objects of the sleeve-cavity task: the sleeve
# (object 1, in gripper 1), the cavity (object 2, clamped on manipulator 3; end chamfer, 10 µm
# clearance fit) and the glue needle in gripper 2 (its dispenser is `glue`).
# Units: mm, deg, kg. The world origin is the assembly point under the cavity.
defaults:
  - schema
  - _self_

name: precision
table_size: [160.0, 160.0, 10.0]
manipulators:
  m1:  # manipulator 1: x, y, z translation, carries gripper 1 with the sleeve
    base: [0.0, 0.0, 70.0]
    axes:
      x: {type: prismatic, axis: [1, 0, 0], limits: [-20, 20], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.3, size: [16, 12, 6], stiffness: 1.0e4, color: [0.2, 0.2, 0.22, 1.0]}
      y: {type: prismatic, axis: [0, 1, 0], limits: [-20, 20], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.2, size: [10, 10, 6], stiffness: 1.0e4, color: [0.2, 0.2, 0.22, 1.0]}
      z: {type: prismatic, axis: [0, 0, 1], offset: [0, 0, -22], limits: [-20, 20], max_velocity: 2,
          max_acceleration: 20, resolution: 0.001, mass: 0.1, size: [3, 3, 30], stiffness: 1.0e4,
          color: [0.15, 0.15, 0.17, 1.0]}
    gripper:
      name: gripper1
      stroke: 2.2  # mm each finger opens from the centre line (the sleeve's radius is 1.65)
      palm_size: [3.6, 3.6, 1.0]
      finger_size: [1.2, 0.6, 1.2]  # short: 1.8 mm of the sleeve below them stays in view
      grip_force: 500.0
      max_velocity: 2.0
      mass: 0.005
      color: [0.1, 0.1, 0.12, 1.0]
  m2:  # manipulator 2: x, y, z translation, carries gripper 2 with the glue needle
    base: [3.3, 0.0, 76.55]  # the needle in view: sharp in the side view, behind the sleeve in the mid view
    axes:
      x: {type: prismatic, axis: [1, 0, 0], limits: [-20, 20], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.3, size: [8, 8, 4], stiffness: 1.0e4, color: [0.2, 0.2, 0.22, 1.0]}
      y: {type: prismatic, axis: [0, 1, 0], limits: [-20, 20], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.2, size: [6, 6, 4], stiffness: 1.0e4, color: [0.2, 0.2, 0.22, 1.0]}
      z: {type: prismatic, axis: [0, 0, 1], offset: [0, 0, -24], limits: [-20, 20], max_velocity: 2,
          max_acceleration: 20, resolution: 0.001, mass: 0.1, size: [2, 2, 36], stiffness: 1.0e4,
          color: [0.15, 0.15, 0.17, 1.0]}
    gripper:
      name: gripper2
      stroke: 0.6
      palm_size: [2.0, 2.0, 1.0]
      finger_size: [0.8, 0.4, 1.5]
      grip_force: 300.0
      max_velocity: 2.0
      mass: 0.005
      color: [0.1, 0.1, 0.12, 1.0]
  m3:  # manipulator 3: vertical lift and three rotation stages, the 3-D force sensor at its wrist
    base: [0.0, 0.0, 0.0]
    base_rpy: [180.0, 0.0, 0.0]  # stands up from the table; axis directions are in its flipped frame
    axes:
      z: {type: prismatic, axis: [0, 0, -1], offset: [0, 0, -4], limits: [-5, 5], max_velocity: 2,
          max_acceleration: 40, resolution: 0.001, mass: 0.5, size: [30, 30, 8], stiffness: 1.0e5,
          color: [0.3, 0.3, 0.33, 1.0]}
      rx: {type: revolute, axis: [1, 0, 0], offset: [0, 0, -6], limits: [-5, 5], max_velocity: 2,
           max_acceleration: 20, resolution: 0.001, mass: 0.3, size: [24, 24, 4], stiffness: 1.0e6,
           color: [0.35, 0.35, 0.38, 1.0]}
      ry: {type: revolute, axis: [0, -1, 0], offset: [0, 0, -4], limits: [-5, 5], max_velocity: 2,
           max_acceleration: 20, resolution: 0.001, mass: 0.2, size: [20, 20, 4], stiffness: 1.0e6,
           color: [0.35, 0.35, 0.38, 1.0]}
      rz: {type: revolute, axis: [0, 0, -1], offset: [0, 0, -4], limits: [-180, 180], max_velocity: 10,
           max_acceleration: 40, resolution: 0.02, mass: 0.1, size: [14, 14, 4], stiffness: 3.0e5,
           color: [0.35, 0.35, 0.38, 1.0]}
    ft_sensor:
      name: m3  # /wrench/m3
      flange_size: [8.0, 8.0, 2.0]
      filter: {order: 2, cutoff_hz: 20.0}
  focus_side:  # focus stages: each microscope slides along its optical axis (lens 8 mm under the stage)
    base: [0.0, -91.0, 34.0]
    axes:
      f: {type: prismatic, axis: [0, 1, 0], limits: [-5, 5], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.2, size: [10, 30, 10], color: [0.12, 0.12, 0.14, 1.0]}
  focus_mid:
    base: [-92.4, 0.0, 34.0]
    axes:
      f: {type: prismatic, axis: [1, 0, 0], limits: [-5, 5], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.2, size: [30, 10, 10], color: [0.12, 0.12, 0.14, 1.0]}
  focus_up:
    base: [60.0, 60.0, 118.85]
    axes:
      f: {type: prismatic, axis: [-0.5, -0.5, -0.70711], limits: [-5, 5], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.2, size: [10, 10, 10], color: [0.12, 0.12, 0.14, 1.0]}
fixtures:
  holder: {link: m3/palm, parts: [cavity], clamped: true}
cameras:
  side:  # camera 2 (side view, image 1 of the state): looks along +y
    width: 320
    height: 240
    fov_y: 3.6  # 7.6 mm x 5.7 mm at the working distance: 24 µm per pixel
    position: [0.0, 0.0, -8.0]
    target: [0.0, 100.0, -8.0]
    up: [0.0, 0.0, 1.0]
    near: 40.0
    far: 400.0
    rate: 0.0  # images on demand (a demonstration's or an execution's step), not on a clock
    encoding: png
    mount: focus_side/f
    lights: [back_side]
    focus_distance: 91.0  # mm in front of the lens (the assembly axis at f = 0)
    depth_of_field: 0.4  # mm (Navitar 0.04-0.43 mm)
    blur_per_mm: 2.0  # px of Gaussian sigma per mm outside the depth of field
  mid:  # camera 1 (mid view, image 2 of the state): looks along +x, level with the side view, so the
    # ends' silhouettes in both views are the same object points (the epipolar constraint holds)
    width: 320
    height: 240
    fov_y: 3.6
    position: [0.0, 0.0, -8.0]
    target: [100.0, 0.0, -8.0]
    up: [0.0, 0.0, 1.0]
    near: 40.0
    far: 400.0
    rate: 0.0
    encoding: png
    mount: focus_mid/f
    lights: [back_mid]
    focus_distance: 92.4
    depth_of_field: 0.4
    blur_per_mm: 2.0
  up:  # camera 3 (up view): looks down on the objects from above, obliquely past manipulator 1
    width: 320
    height: 240
    fov_y: 5.0
    position: [0.0, 0.0, -8.0]
    target: [-50.0, -50.0, -78.711]
    up: [0.0, 0.0, 1.0]
    near: 40.0
    far: 400.0
    rate: 2.0  # a monitoring view: a stream on a clock (the vision reads side and mid)
    encoding: png
    mount: focus_up/f
    lights: [ring]
    focus_distance: 120.0
    depth_of_field: 0.4
    blur_per_mm: 2.0
  overview:
    width: 320
    height: 240
    fov_y: 30.0
    position: [90.0, -110.0, 70.0]
    target: [0.0, 0.0, 20.0]
    rate: 2.0  # a monitoring view: a stream on a clock (the vision reads side and mid)
    lights: [room]
lights:
  room: {direction: [0.3, -0.5, 1.0], intensity: 1.0}
  back_side: {direction: [0.1, -1.0, 0.3], intensity: 1.0}  # backlight of the side view
  back_mid: {direction: [-1.0, 0.1, 0.3], intensity: 1.0}
  ring: {direction: [0.5, 0.5, 1.0], intensity: 1.0}  # ring light of the up view
parts:
  backlight_side:  # diffuse backlight panels behind the objects, far out of focus
    kind: block
    size: [40.0, 2.0, 40.0]
    position: [0.0, 45.0]
    color: [0.95, 0.95, 0.95, 1.0]
  backlight_mid:
    kind: block
    size: [2.0, 40.0, 40.0]
    position: [45.0, 0.0]
    color: [0.95, 0.95, 0.95, 1.0]
  cavity:  # object 2: a cylinder with an end chamfer, clamped on manipulator 3
    kind: peg
    shape: cylinder
    radius: 1.35
    length: 2.8
    chamfer: 0.1
    visual_segments: 96  # drawn as a 96-sided prism (TinyRenderer's own cylinder tilts its silhouette ~1° in the mid view); collides as the exact cylinder
    mass: 0.0005
    support: m3/palm
    inertia_scale: 100.0  # rigid welds (see PartConfig)
    color: [0.55, 0.5, 0.42, 1.0]
  sleeve:  # object 1: a tube the cavity fits into with 10 µm diametral clearance, held by gripper 1
    kind: hole
    radius: ${..cavity.radius}
    clearance: 0.01
    depth: 3.0
    wall: 0.295  # outer diameter 3.3 mm
    chamfer: 0.0
    segments: 24
    mass: 0.0003
    held_by: m1
    inertia_scale: 100.0  # rigid welds (see PartConfig)
    color: [0.3, 0.32, 0.36, 1.0]
  needle:  # the glue needle, held by gripper 2
    kind: peg
    shape: cylinder
    radius: 0.2
    length: 6.0
    mass: 0.0002
    held_by: m2
    inertia_scale: 100.0  # rigid welds (see PartConfig)
    color: [0.2, 0.2, 0.22, 1.0]  # dark steel: it shows against the backlights
dispensers:
  glue: {tool: needle, rate: 20.0}  # nl/s while on; the dispensed volume is on /io
