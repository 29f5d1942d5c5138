# The proposal's two-finger LLR hand (appendix A.5, Figure A.3, Table A.1), spelled out: the
# same model as `hand: {preset: proposal_llr_2f}` (host/softgrasp/sim/hand_presets.cpp says
# where every number comes from). Each finger: two linear joints moving the finger parallel to
# the (y0, z0) plane and a revolving joint about an axis parallel to y0 (A.5), three 0.2 m rod
# links of 0.1 kg (Table A.1), joint friction 0.001 N*s/m, N*m*s/rad (Table A.1 "fric").
# Not in the proposal (chosen): base poses, joint ranges, 10 mm rod diameter, 12.5 mm tip.
# The object of A.5 is an ellipsoid with semi-axes 50/70/100 mm at the origin; the swing rod
# hangs down at q = 0 ("fingertips folded down") and reaches x = +-0.05 m at q = pi/2.
hand:
  name: proposal_llr_2f
  fingers:
    - name: right
      base: {position_m: [0.25, 0, 0], rpy_rad: [0, 0, 0]}
      joints:
        - name: slide_y
          type: prismatic
          origin: {position_m: [0, 0, 0], rpy_rad: [0, 0, 0]}
          axis: [0, 1, 0]
          limits: [-0.3, 0.3]
          damping: 0.001
          mass_kg: 0.1
          com_m: [0, 0, 0]
          # solid rod, 0.2 m along y, 5 mm radius: m (3 r^2 + L^2) / 12 across, m r^2 / 2 along
          inertia_kg_m2: [3.339583333333334e-4, 1.25e-6, 3.339583333333334e-4, 0, 0, 0]
          home: 0
        - name: slide_z
          type: prismatic
          axis: [0, 0, 1]
          limits: [-0.3, 0.3]
          damping: 0.001
          mass_kg: 0.1
          com_m: [0, 0, 0.1]          # 0.2 m rod standing above the swing joint
          inertia_kg_m2: [3.339583333333334e-4, 3.339583333333334e-4, 1.25e-6, 0, 0, 0]
          home: 0
        - name: swing
          type: revolute
          axis: [0, 1, 0]
          limits: [-1.5707963267948966, 1.5707963267948966]
          damping: 0.001
          mass_kg: 0.1
          com_m: [0, 0, -0.1]         # 0.2 m rod hanging down at q = 0
          inertia_kg_m2: [3.339583333333334e-4, 3.339583333333334e-4, 1.25e-6, 0, 0, 0]
          home: 0
      tip:
        center_m: [0, 0, -0.2]
        radius_m: 0.0125
        material: {G_Pa: 6.0e5, nu: 0.4}   # Table A.1: G = 0.0006e9 Pa, nu = 0.4
    - name: left                    # mirror image: base turned by yaw pi, closes with positive q
      base: {position_m: [-0.25, 0, 0], rpy_rad: [0, 0, 3.141592653589793]}
      joints:
        - {name: slide_y, type: prismatic, axis: [0, 1, 0], limits: [-0.3, 0.3], damping: 0.001, mass_kg: 0.1,
           com_m: [0, 0, 0], inertia_kg_m2: [3.339583333333334e-4, 1.25e-6, 3.339583333333334e-4, 0, 0, 0], home: 0}
        - {name: slide_z, type: prismatic, axis: [0, 0, 1], limits: [-0.3, 0.3], damping: 0.001, mass_kg: 0.1,
           com_m: [0, 0, 0.1], inertia_kg_m2: [3.339583333333334e-4, 3.339583333333334e-4, 1.25e-6, 0, 0, 0], home: 0}
        - {name: swing, type: revolute, axis: [0, 1, 0], limits: [-1.5707963267948966, 1.5707963267948966],
           damping: 0.001, mass_kg: 0.1, com_m: [0, 0, -0.1],
           inertia_kg_m2: [3.339583333333334e-4, 3.339583333333334e-4, 1.25e-6, 0, 0, 0], home: 0}
      tip: {center_m: [0, 0, -0.2], radius_m: 0.0125, material: {G_Pa: 6.0e5, nu: 0.4}}
