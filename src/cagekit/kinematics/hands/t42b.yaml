# T42b: a two-link under-actuated finger opposite a one-link thumb, one servo each (docs: The model, Under-actuated fingers and passive caging;
# the hand of the dissertation's case study).  The finger is t42's right finger (0.63 / 0.37 links,
# tendon-driven, input in [0, 1]); the thumb is one rigid link of the full finger length, on its own
# position-controlled servo (input: its joint angle, rad, as for any fully actuated joint), mirrored
# to the left side so that it closes toward the finger.  Palm as t42f: bases at x = +-0.25.
name: t42b
palm_width: 0.5
fingers:
  - side: right
    base: [0.25, 0.0]
    joints:
      - {type: R, length: 0.63, range: [0.0, 3.141592653589793]}
      - {type: R, length: 0.37, range: [0.0, 1.5707963267948966]}
    coupling:
      pulley_radii: [0.10, 0.075]
      stiffness: [0.025, 0.025]
  - side: left
    base: [-0.25, 0.0]
    joints:
      - {type: R, length: 1.0, range: [0.0, 3.141592653589793], torque: 1.0}
