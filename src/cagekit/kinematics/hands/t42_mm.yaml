# The Yale OpenHand Model T42 in physical units (metres, N m), under-actuated as the real hand: the
# dissertation's planning setting (Bircher 2022, chapter on energy-gradient graphs: a T42, 10 x 10 inputs
# over its two actuators, cylinders of radius 18, 22 and 27 mm).  Geometry as builtin:t42f_mm (links 62.5
# and 37.5 mm, proximal pivots 60 mm apart, proximal joint from 60 to 180 degrees, distal 0 to 90 degrees
# relative; sources in that file and docs/t42.md).  Each finger is driven by one tendon across both joints
# against a torsion spring at each (docs: The model, Under-actuated fingers and passive caging): pulley radii 10 and 7.5 mm and equal springs, the
# passive study's r_p = 0.10, r_d = 0.075 (of a 100 mm finger) and k_p = k_d, so in free swing the distal
# joint closes at 0.75 times the proximal one.  The spring stiffness (0.05 N m / rad) is a nominal value
# (the T42's springs are not in its CAD); the motor's tension defaults to twice the largest free-swing
# tension.  Inputs: one per finger, in [0, 1] (0 open, 1 the tendon fully reeled in).
name: t42_mm
units: {length: m, torque: N m}
palm_width: 0.060
finger:
  joints:
    - {type: R, length: 0.0625, range: [1.0471975511965976, 3.141592653589793]}
    - {type: R, length: 0.0375, range: [0.0, 1.5707963267948966]}
  coupling:
    pulley_radii: [0.010, 0.0075]
    stiffness: [0.05, 0.05]
