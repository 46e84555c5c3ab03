# The oblique precision cell (cell=precision_oblique) with its two state microscopes at seed 001's
# object-space pixel size: 3.45 µm sensor pixels behind the Navitar zoom at its lowest 0.7x are
# 4.93 µm at the object (section VII.A). The field stays 7.6 x 5.7 mm (fov 3.6°), read out at
# 1600 x 1200 px: 4.77 µm per pixel in the side view (91 mm), 4.86 µm in the mid view (92.4 mm).
# The defocus blur keeps its width in mm (2 px per mm at 24 µm is 10 px per mm here). No
# supersampling: each image is 24x the 320 x 240 one's pixels, 8-16x its render time
# (bench/microscope_pixels.py). README: "The paper's pixel size".
defaults:
  - precision_oblique
  - _self_

cameras:
  side:
    width: 1600
    height: 1200
    supersample: 1
    blur_per_mm: 10.0
  mid:
    width: 1600
    height: 1200
    supersample: 1
    blur_per_mm: 10.0
