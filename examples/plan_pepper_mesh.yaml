# A three-finger grasp of a sweet pepper given as a triangle mesh, as a scan would give it:
# examples/objects/pepper_lobed.ply (written by `softgrasp-shapes --out-dir examples/objects`:
# four lobes, a shoulder around the stem, 5120 triangles, in millimetres). The preset supplies
# material, mass, friction and damage limit; the mesh supplies the shape (its curvature from
# local quadric fits gives the Hertz radii).
#   build/bin/softgrasp plan examples/plan_pepper_mesh.yaml --view pepper.html
object:
  preset: sweet_pepper
  mesh: {file: objects/pepper_lobed.ply, units: mm}
fingertip: {preset: dragon_skin_30}
k: 3
loads:
  - {family: gravity, directions: 26}
constraints:
  min_distance_m: 0.025
  exclusions: [{label: stem, axis: [0, 0, 1], half_angle_rad: 0.5}]
starts: 3
