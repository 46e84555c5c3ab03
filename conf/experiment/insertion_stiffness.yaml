# @package _global_
# Seed 001, force: the compliant insertion and its stiffness modulation (section VII.B.4-5, Table II,
# Fig. 10). The teacher inserts the sleeve over the cavity from an aligned start (10 µm alignment
# error, object 1 inclined up to ±0.5° to object 2 in each view (manipulator 3 turns object 2)), moving it down and
# correcting sideways to keep the force in range; `workbench learn` fits the motion DS (SEDS, K = 3)
# and the coupled force (GMR, K = 3, the ±3σ band) and the stiffness profile; `workbench evaluate`
# executes the insertion under the attitude settings A-E with each modulation method (proposed,
# stiffness_profile, constant); `workbench report` writes Table II, Fig. 10 and insertion.csv.
defaults:
  - override /cell: precision
  - override /demo: precision

name: insertion_stiffness
cell:  # contact that jams as the paper's: rigid parts in rigid chains (README, "Contact that jams")
  manipulators:
    m1:  # stages far stiffer than the controller's Λ = 10 mN/µm: 200 mN/µm deflects 1 µm (the axes'
      #  resolution) under Table II's largest forces; the z carriage heavy enough for that spring at dt 1 ms
      #  (stepping mode, quasi-static: 200 mm/s² completes a 10 µm step in 14 ms, 20 took 45)
      axes:
        x: {stiffness: 2.0e5, max_acceleration: 200}
        y: {stiffness: 2.0e5, max_acceleration: 200}
        z: {stiffness: 2.0e5, mass: 0.5, max_acceleration: 200}
      wrist: {stiffness: 2.0e4}  # the grasp's rotational compliance (README, "Contact that jams")
    m3:
      axes:
        z: {stiffness: 2.0e5}
        rx: {stiffness: 2.0e6}  # mN·mm/rad: 200 mN at the cavity's 1.5 mm lever turns it 0.009° (5e6 rings at dt 1 ms)
        ry: {stiffness: 2.0e6}
  parts:
    sleeve: {hold: rigid, segments: 60}  # 60 faces: the polygon's corners 1.9 µm out, <= 1/4 of the 10 µm fit
    cavity: {hold: rigid}
  fixtures:
    holder: {parts: [], clamped: false}  # the cavity is part of manipulator 3's chain
demos: 10
record:
  rates: {state: 50.0, wrench: 250.0}
precision:
  task: sleeve_insertion
  settle: 0.02  # s after each step: the stiff stages ring down in < 10 ms (5x fewer physics steps than 0.05 + 20 mm/s²)
  full_demos: 10
  start_xy: 0.01  # mm: the alignment error the pose alignment leaves
  start_xy_wide: 0.01
  start_gap: [0.99, 1.01]  # the pose alignment leaves a precise gap (ξm is relative to the start)
  start_attitude: 0.5  # the paper's range (the settings B-E are ±0.5° in each view)
  lateral_force: 0.05  # N: the teacher lets forces rise further before correcting sideways (paper: within 100 mN)
learn:
  fcm_components: 3  # the paper's K = 2 leaves a sluggish attractor: 92 DS steps and 21 µm short, K = 3: 68, 10 µm
  coupled_components: 3  # section VII.B.4
evaluate:
  max_steps: 400  # the stiffness profile method inserts slowly (paper: up to 159 steps)
  executions: 1  # per method and attitude (more over --multirun seeds: new start offsets)
  attitudes: [A, B, C, D, E]  # evaluate.attitude_settings: object 1's [side, mid] inclination, deg (section VII.B.5)
