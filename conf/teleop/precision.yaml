# @package _global_
# The precision cell's console (seed 001): µm-scale jogs, the objects of image feature attention.
name: teleop_precision
teleop:
  steps_mm: [0.001, 0.01, 0.1, 1.0]
  steps_deg: [0.001, 0.01, 0.1, 1.0]
  step: 2
  objects:  # manipulator operated -> [object 1, object 2]: the sleeve over the cavity, the needle over the sleeve
    m1: [sleeve, cavity]
    m2: [needle, sleeve]
    m3: [sleeve, cavity]
  force_limit: 1.0
