# H1, one of the dissertation's new designs (docs: The model, Spatial hands: fingers 1, 2 = R 0 pi/2 0 0;
# The palm links (a swivel arm under the palm, a slider running in it) are marked collide: false: they
# move the finger but are part of the palm, which objects rest on.
# P 0 pi/2 0.5 -pi/2; R 0.5 0 0 0; finger 3 = P 0 pi/2 0.5 0; R 0.5 0 0 0).
# Fingers 1 and 2 face each other along x (bases at x = +-0.5): joint 1 swings a telescoping link
# (the P joint, extension [0.25, 0.5]) in the vertical x-z plane, from flat outward (0) over to flat
# across the palm (pi); the distal joint's axis lies in that plane, perpendicular to the telescope, so the
# distal link (0.5) swings sideways, out of the plane: from pointing +y (finger 1; -y for finger 2, which is
# finger 1 turned half a turn about the palm normal) at 0, through straight (pi/2), to the other side (pi).
# Finger 3 is an H2 finger (palm slider [0, 0.5] and one link) on the -y edge, sliding toward the centre.
kind: spatial
name: h1
description: "H1 (new design), 8 actuators; two swing-telescope fingers with sideways distal joints and a slider finger."
palm: [0.5, 0.5]
link_radius: 0.08          # capsule links (about a 16 %-of-finger-length wide finger)
fingers:
  - name: finger 1
    base: {origin: [0.5, 0, 0], x: [0, 0, 1], z: [0, -1, 0]}
    joints: &tele
      - {type: R, alpha: pi/2, range: [0, pi]}
      - {type: P, alpha: pi/2, d: 0.5, theta: -pi/2, range: [0.25, 0.5]}
      - {type: R, a: 0.5, range: [0, pi]}
  - name: finger 2
    base: {origin: [-0.5, 0, 0], x: [0, 0, 1], z: [0, 1, 0]}
    joints: *tele
  - name: finger 3
    base: {origin: [0, -0.5, 0], x: [0, 0, 1], z: [0, 1, 0]}
    joints:
      - {type: P, alpha: pi/2, d: 0.5, range: [0, 0.5], collide: false}   # slider in the palm
      - {type: R, a: 0.5, range: [-pi/2, pi/2]}
