# The precision cell with its mid view (camera 1) 10° above the horizontal, looking down on the
# assembly point: an oblique mid view as in seed 001's Fig. 1, so the epipolar lines in the side
# view slope by ~10° and eq. 11 ties v1 to u1, u2 and v2 (`cell=precision`'s level, orthogonal views
# reduce it to v1 ≈ v2). Steeper, the sleeve's and the cavity's end ellipses meet in the mid image at
# the 1 mm target gap (each reaches ρ sin α towards the other: 0.52 mm together at 10°, 1.5 mm at
# 30°). The two-view features there are the end faces' centres, fitted to the rim ellipses
# (workbench.vision.objects), so both views see the same object points. Both microscopes render
# at 2x and average down (supersample): the tilted view keystones vertical edges across pixel
# columns, and TinyRenderer does not antialias. README: "The oblique mid view".
defaults:
  - precision
  - _self_

manipulators:
  focus_mid:  # the focus stage along the tilted optical axis, its lens 92.4 mm from the assembly point
    base: [-90.996, 0.0, 50.045]
    axes:
      f: {type: prismatic, axis: [0.98481, 0, -0.17365], limits: [-5, 5], max_velocity: 2, max_acceleration: 20,
          resolution: 0.001, mass: 0.2, size: [30, 10, 10], color: [0.12, 0.12, 0.14, 1.0]}
cameras:
  side:
    supersample: 2
  mid:
    target: [98.481, 0.0, -25.365]
    supersample: 2
