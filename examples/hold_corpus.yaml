# The corpus of `bench_hold_corpus` (issue 15 item 4, "one verdict from plan to hardware"):
# plans made as `softgrasp plan` makes them, each judged at several setpoint scales, per load, by
# `softgrasp sim --hold` and by the compliant response's prediction (grasp/hold_prediction.hpp).
# linf plans at their own setpoints (x1: eq. 3.4's largest normal force per contact) carry loads
# near and beyond slip; the scales move the same grasp below and above it, so both verdicts occur.
#   build/bench/bench_hold_corpus examples/hold_corpus.yaml build/hold_corpus --jobs 2
# A plan entry: {name, file: PLAN_INPUT (relative to this file)} or {name, plan: {...inline...}},
# optionally its own `scales`. Preload plans (`criterion: preload`, issue 15 item 3, planned at
# their own setpoints with input.contacts[].preload_N) go here too when the planner writes them:
# their x1 is the setpoint the planner chose for the hand.
scales: [0.8, 1.0, 1.5, 2.5]
plans:
  - {name: apple_point_k3, file: apple_plan.yaml}
  - name: apple_soft_k2
    plan:
      object: {preset: apple}
      k: 2
      model: soft
      constraints: {min_distance_m: 0.025}
      starts: 3
  - name: sweet_pepper_point_k3
    plan: {object: {preset: sweet_pepper}, k: 3, constraints: {min_distance_m: 0.025}, starts: 3}
  - name: sweet_pepper_soft_k2
    plan: {object: {preset: sweet_pepper}, k: 2, model: soft, constraints: {min_distance_m: 0.025}, starts: 3}
  - name: tomato_point_k3
    plan: {object: {preset: tomato}, k: 3, constraints: {min_distance_m: 0.025}, starts: 3}
  - name: tomato_soft_k3
    plan: {object: {preset: tomato}, k: 3, model: soft, constraints: {min_distance_m: 0.025}, starts: 3}
  # A lemon-like superquadric: prolate, pinched towards the tips (e1 > 1). Values assumed (no
  # lemon in the presets' published sources): 56 x 56 x 76 mm, 120 g, peel E 3 MPa, nu 0.35, mu 0.4,
  # damage 0.3 MPa.
  - name: lemon_soft_k3
    plan:
      object: &lemon
        name: lemon
        superquadric: {semi_axes_m: [0.028, 0.028, 0.038], exponents: [1.3, 1.0]}
        material: {E_Pa: 3.0e6, nu: 0.35}
        mass_kg: 0.12
        mu: 0.4
        damage: {max_pressure_Pa: 3.0e5}
      k: 3
      model: soft
      constraints: {min_distance_m: 0.025}
      starts: 3
  - name: lemon_point_k3
    plan: {object: *lemon, k: 3, model: point, constraints: {min_distance_m: 0.025}, starts: 3}
  - {name: pepper_mesh_k3, file: plan_pepper_mesh.yaml}
  - {name: pepper_composite_k3, file: plan_pepper_composite.yaml}
