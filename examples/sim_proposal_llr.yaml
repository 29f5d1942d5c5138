# The proposal's simulation (appendix A.5, Figure A.3/A.4, Table A.1): an ellipsoid of radii
# 50/70/100 mm and 1 kg, two LLR fingers on both sides along x, the object starting at
# (0, 0.2, 0.1) m with the fingertips folded down and out of contact, driven to the origin by the
# grip controller A.9-A.13 (position control engaged on contact through A.19); gravity off.
# Run: softgrasp sim examples/sim_proposal_llr.yaml --out OUT
name: proposal_a5
hand: {preset: proposal_llr_2f}    # Table A.1 links: 0.2 m, 0.1 kg, joint friction 0.001
object:
  preset: proposal_ellipsoid       # 50/70/100 mm, 1 kg, G = 0.6 MPa, nu = 0.4 (Table A.1)
initial:
  object: {position_m: [0.0, 0.2, 0.1]}
target: {position_m: [0, 0, 0], rpy_rad: [0, 0, 0]}
contact:
  mu: 1.0                          # not in Table A.1 (its 0.01 is A.18's torsional viscosity): assumed
  relaxation_time_s: 0.002         # contact viscoelasticity (A.4), not given: assumed
  torsion_viscosity: 0.01          # Table A.1 mu, A.18
controller:
  penetration_m: 0.4               # delta_pen of A.9, not given: with Kp_grasp = 5 N/m about 2 N of
                                   # grip, so that friction carries A.12's ~1.6 N per finger at contact
  kp_grasp: [5, 5, 5]              # Table A.1
  kd_grasp: [1, 1, 1]
  kp_pos: [10, 10, 10]
  kd_pos: [2, 2, 2]
  # A.19: a = 2000 1/m; "in contact" when the tip is within 1 mm of the surface; the nominal
  # point of A.9 re-anchored where the tip lands (controller.hpp, latch_contact). Deviations
  # (README, softgrasp sim): delta_pen is 0.05 m before contact and engaged through A.19's s
  # (penetration_approach_m), else the 0.4 m aims the approach through the object; the latched
  # point keeps the nominal normal (latch_normal: false: antipodal pushes that cancel); A.11-A.12
  # keep the nominal points (latch_position: false: on the grip axis, so the roll about it, which
  # two point contacts cannot control, does not move the object off target).
  engage: {gain_per_m: 2.0e3, radius_m: 1.0e-3, on: surface, latch: true, latch_normal: false,
           latch_position: false, penetration_approach_m: 0.05}
  contacts: [{point_m: [0.05, 0, 0]}, {point_m: [-0.05, 0, 0]}]   # the x vertices (fingers along x_0)
gravity_m_s2: [0, 0, 0]            # Table A.1
duration_s: 5.0
output_dt_s: 0.005
# The accuracy: tolerance_m is the position error allowed per step (accuracy.hpp); the end point's
# error against a converged reference follows it (README, bench_sim_accuracy).
integrator: {method: adaptive, tolerance_m: 1.0e-6, max_step_s: 0.005}
