# Fully actuated two-finger, two-link hand in the proportions of the Yale OpenHand T42.
# Links are 0.63 and 0.37 of the finger length (the T42's proximal/distal split, the documentation (The model, Spatial hands));
# the finger bases sit 0.25 either side of the palm centre (a palm of width 0.5 finger lengths).
# Each joint has its own position-controlled, back-drivable motor of unit torque.
name: t42f
palm_width: 0.5
finger:
  joints:
    - {type: R, length: 0.63, range: [0.0, 3.141592653589793], torque: 1.0}
    - {type: R, length: 0.37, range: [0.0, 1.5707963267948966], torque: 1.0}
