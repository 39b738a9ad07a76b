# Yale OpenHand T42, fully actuated (docs: The model, Spatial hands: fingers 1, 2 = R 0.63 0 0 0; R 0.37 0 0 0).
# Source: Ma & Dollar, "Yale OpenHand Project" (T42: two opposed two-link fingers on a flat palm);
# link split from the dissertation's table.  Placement: the two fingers face each other across the
# palm along x, bases at x = +-0.25 (a palm 0.5 finger lengths wide, as the planar builtin:t42f);
# each finger flexes in the x-z plane: frame 0 has x outward along the palm (joint 1 = 0: the
# finger lies flat, pointing away from the centre; pi: swept across the palm), z = the flexion axis.
kind: spatial
name: t42f
description: "Yale OpenHand T42, fully actuated (4 actuators); two opposed two-link fingers."
palm: [0.35, 0.2]
link_radius: 0.08          # capsule links (about a 16 %-of-finger-length wide finger)
fingers:
  - name: finger 1
    base: {origin: [0.25, 0, 0], x: [1, 0, 0], z: [0, -1, 0]}
    joints: &t42
      - {type: R, a: 0.63, range: [0, pi]}
      - {type: R, a: 0.37, range: [0, pi/2]}
  - name: finger 2
    base: {origin: [-0.25, 0, 0], x: [-1, 0, 0], z: [0, 1, 0]}
    joints: *t42
