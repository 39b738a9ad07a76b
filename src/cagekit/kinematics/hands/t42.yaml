# Under-actuated two-finger hand in the proportions of the Yale OpenHand T42 (docs: The model, Under-actuated fingers and passive caging; Spatial hands).
# Same links (0.63 / 0.37 of the finger length) and palm (0.5, bases at x = +-0.25) as t42f, but
# each finger is tendon-driven: one servo reels in one tendon across both joints, against a torsion
# spring at each joint.  The pulley radii and springs are the middle of the passive-caging study's
# range (the dissertation's table, docs: The model, Under-actuated fingers and passive caging): r_p = 0.10, r_d = 0.075, k_p = k_d = 0.025, so the distal joint
# closes at (k_p r_d) / (k_d r_p) = 0.75 times the proximal one in free swing.  The motor's tension
# defaults to twice the largest free-swing tension.  Inputs: one per finger, in [0, 1].
name: t42
palm_width: 0.5
finger:
  joints:
    - {type: R, length: 0.63, range: [0.0, 3.141592653589793]}
    - {type: R, length: 0.37, range: [0.0, 1.5707963267948966]}
  coupling:
    pulley_radii: [0.10, 0.075]
    stiffness: [0.025, 0.025]
