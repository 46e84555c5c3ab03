# @package _global_
# Seed 000 end to end: the modular cell, AMP demonstrations of 13 parts, HMM skill learning
# against GMR/LWR, BLEU report, closed-loop gear assembly. Demo i assembles part i % 13.
defaults:
  - override /cell: modular
  - override /demo: amp

name: amp_hmm
demos: 13
record:
  rates: {state: 50.0, wrench: 250.0}
amp:
  # section VI.A: parts 1,2,3,6,7,8 {grasp, handover, alignment, insert1}; 4 {grasp, handover,
  # insert2}; 5 {grasp, insert2}; 9,10 {grasp, insert1}; 11,12,13 {grasp, alignment, insert1}.
  # Our drawings: fits that need the alignment have a placement error larger than their
  # clearance; insert2 parts are tight fits pressed home; 9 and 10 have generous chamfers.
  order: [part01, part02, part03, part04, part05, part06, part07, part08, part09, part10, part11, part12, part13]
  parts:
    part01: {skills: [grasp, handover, alignment, insert1], radius: 3.0, length: 32.0, clearance: 0.06}
    part02: {skills: [grasp, handover, alignment, insert1], radius: 3.5, length: 34.0, clearance: 0.08,
             color: [0.8, 0.45, 0.25, 1.0]}
    part03: {skills: [grasp, handover, alignment, insert1], radius: 4.0, length: 32.0, clearance: 0.1,
             color: [0.35, 0.6, 0.8, 1.0]}
    part04: {skills: [grasp, handover, insert2], radius: 4.0, length: 34.0, clearance: 0.02, chamfer: 0.5,
             placement_error: 0.03, color: [0.6, 0.6, 0.65, 1.0]}
    part05: {skills: [grasp, insert2], radius: 3.5, length: 32.0, clearance: 0.02, chamfer: 0.5,
             placement_error: 0.03, color: [0.7, 0.7, 0.4, 1.0]}
    part06: {skills: [grasp, handover, alignment, insert1], radius: 4.5, length: 34.0, clearance: 0.08,
             color: [0.5, 0.75, 0.45, 1.0]}
    part07: {skills: [grasp, handover, alignment, insert1], radius: 5.0, length: 36.0, clearance: 0.1,
             color: [0.75, 0.4, 0.6, 1.0]}
    part08: {skills: [grasp, handover, alignment, insert1], radius: 5.5, length: 36.0, clearance: 0.12,
             color: [0.9, 0.6, 0.35, 1.0]}
    part09: {skills: [grasp, insert1], radius: 4.5, length: 32.0, clearance: 0.3, chamfer: 0.8,
             placement_error: 0.05, color: [0.4, 0.5, 0.85, 1.0]}
    part10: {skills: [grasp, insert1], shape: box, radius: 4.0, length: 32.0, clearance: 0.3, chamfer: 0.8,
             placement_error: 0.05, color: [0.8, 0.3, 0.3, 1.0]}
    part11: {skills: [grasp, alignment, insert1], shape: box, radius: 3.5, length: 32.0, clearance: 0.1,
             placement_yaw_error: 2.0, color: [0.3, 0.7, 0.7, 1.0]}
    part12: {skills: [grasp, alignment, insert1], shape: box, radius: 4.0, length: 34.0, clearance: 0.1,
             placement_yaw_error: 2.0, color: [0.65, 0.55, 0.85, 1.0]}
    part13: {skills: [grasp, alignment, insert1], shape: box, radius: 4.5, length: 34.0, clearance: 0.12,
             placement_yaw_error: 2.0, color: [0.85, 0.8, 0.3, 1.0]}
    # section VI.C: the new part for the closed loop (`workbench evaluate`), not demonstrated: a
    # gear-piece (a ring) down over a gear-shaft clamped on the MAM, 10 µm diametral clearance
    gear: {skills: [grasp, handover, alignment, insert2], fit: ring, radius: 3.5, length: 20.0, wall: 4.0,
           clearance: 0.01, chamfer: 0.5, depth: 16.0, color: [0.75, 0.75, 0.2, 1.0]}
