# The firmware's three-finger hand (firmware/core/hand_config.c, sg_hand_default_config; the
# proposal's Barrett-like experimental hand of 3.5.2, three AX-12A joints per finger), spelled
# out: the same model as `hand: {preset: three_finger_3j}`. The geometry is the firmware's, so
# the simulated plant matches firmware/core/kinematics.c: world = hand frame H (palm centre,
# z out of the palm); finger f's base at radius 40 mm, angle 120 f deg, x radially out; joint
# "spread" about base z; "flex1" about -y 20 mm up; "flex2" about -y 70 mm further; the
# fingertip centre 55 mm beyond. Limits = the firmware's (inside the AX-12A's +-150 deg).
# Masses, COMs, inertias (32 x 50 mm box sections) and damping are plausible values, not
# measurements (see hand_presets.cpp). Home is not the firmware's q_open (0, 0, 0), whose tips
# would stand inside a 40 mm apple at its grasp height: flex1 leans out by 0.3 rad.
hand:
  name: three_finger_3j
  fingers:
    - name: f0
      base: {position_m: [0.04, 0, 0], rpy_rad: [0, 0, 0]}
      joints: &joints
        - name: spread
          type: revolute
          origin: {position_m: [0, 0, 0]}
          axis: [0, 0, 1]
          limits: [-1.0, 1.0]
          damping: 0.01
          mass_kg: 0.060              # flex1 servo (AX-12A, 54.6 g) + bracket
          com_m: [0, 0, 0.010]
          inertia_kg_m2: [1.45e-5, 7.12e-6, 1.762e-5, 0, 0, 0]
          home: 0
        - name: flex1
          type: revolute
          origin: {position_m: [0, 0, 0.020]}
          axis: [0, -1, 0]
          limits: [-0.5, 2.0]
          damping: 0.01
          mass_kg: 0.065              # flex2 servo + bracket
          com_m: [0, 0, 0.035]
          inertia_kg_m2: [4.00833333333333e-5, 3.20883333333333e-5, 1.90883333333333e-5, 0, 0, 0]
          home: -0.3                  # leaning out: tips 77 mm from the palm axis, clear of an apple
        - name: flex2
          type: revolute
          origin: {position_m: [0, 0, 0.070]}
          axis: [0, -1, 0]
          limits: [-0.2, 2.0]
          damping: 0.01
          mass_kg: 0.080              # Nano25 F/T sensor + tip + bracket
          com_m: [0, 0, 0.0275]
          inertia_kg_m2: [3.68333333333333e-5, 2.69933333333333e-5, 2.34933333333333e-5, 0, 0, 0]
          home: 0
      tip: &tip {center_m: [0, 0, 0.055], radius_m: 0.0125, material: dragon_skin_30}
    - name: f1
      base: {position_m: [-0.02, 0.034641016151377546, 0], rpy_rad: [0, 0, 2.0943951023931953]}
      joints: *joints
      tip: *tip
    - name: f2
      base: {position_m: [-0.02, -0.03464101615137754, 0], rpy_rad: [0, 0, 4.1887902047863905]}
      joints: *joints
      tip: *tip
