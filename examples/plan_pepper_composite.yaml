# A sweet pepper with its peduncle as a union of two superquadrics: the body (the sweet_pepper
# preset's shape) and the peduncle, a short rounded cylinder on top that no finger may touch
# (exclude: true). The parts are moved so that the union's centroid is the object's origin.
#   build/bin/softgrasp plan examples/plan_pepper_composite.yaml
object:
  preset: sweet_pepper
  composite:
    - {name: body, superquadric: {semi_axes_m: [0.040, 0.040, 0.045], exponents: [0.8, 0.6]}}
    - {name: peduncle, superquadric: {semi_axes_m: [0.006, 0.006, 0.015], exponents: [0.3, 1.0]},
       position_m: [0, 0, 0.055], exclude: true}
fingertip: {preset: dragon_skin_30}
k: 3
loads:
  - {family: gravity, directions: 26}
  - {family: pull, magnitude_N: 4, direction: [0, 0, 1], point_m: [0, 0, 0.065], label: stem-pull}
constraints:
  min_distance_m: 0.025
starts: 3
