# Model B, the dissertation's own hand (docs: The model, Spatial hands: fingers 1, 2 = P 0 pi/2 0.33 0; R 0.33; R 0.33;
# The palm links (a swivel arm under the palm, a slider running in it) are marked collide: false: they
# move the finger but are part of the palm, which objects rest on.
# fingers 3, 4 = R 0.25 pi/2 0 0; R 0.6; R 0.4).  The physical Model B: 80 mm palm, two opposing
# prismatic fingers (72 mm proximal, 46 mm distal links), two coupled abduction fingers rotating 30
# degrees about the palm axis (57 mm, 46 mm links), eleven Dynamixel XL-320 servos.  The table's
# normalised links are used.  Placement: fingers 1, 2 slide toward each other along x from the palm
# edges at x = +-0.33 (slide range [0, 0.33], the palm half-width, the documentation (Planar design study)), their first link
# standing up at 0 and closing toward the centre (range [-pi/2, pi/2]); fingers 3, 4 face each other
# along y on the palm circle of radius 0.25 (the 0.25 link, as in model_qf), their spread +-15 degrees
# (30 degrees in all) about the opposed position.  As on the physical hand, one servo drives both spread
# joints, mirrored (shared_inputs: finger 4 is the mirror image of finger 3, so one joint value spreads
# them symmetrically): 11 actuators (docs: The model, Spatial hands).  The coupling is modelled at the command; for a
# given command each finger settles independently.
kind: spatial
name: model_b
description: "Model B (dissertation), 11 actuators (one servo drives both spreads); sliders plus spread fingers."
palm: [0.4, 0.4]
link_radius: 0.08          # capsule links (about a 16 %-of-finger-length wide finger)
fingers:
  - name: finger 1
    base: {origin: [0.33, 0, 0], x: [0, 0, 1], z: [-1, 0, 0]}
    joints: &slide
      - {type: P, alpha: pi/2, d: 0.33, range: [0, 0.33], collide: false}   # slider in the palm
      - {type: R, a: 0.33, range: [-pi/2, pi/2]}
      - {type: R, a: 0.33, range: [0, pi/2]}
  - name: finger 2
    base: {origin: [-0.33, 0, 0], x: [0, 0, 1], z: [1, 0, 0]}
    joints: *slide
  - name: finger 3
    base: {origin: [0, 0, 0], x: [0, -1, 0], z: [0, 0, 1]}
    joints: &spread
      - {type: R, a: 0.25, alpha: pi/2, range: [-pi/12, pi/12], collide: false}   # swivel under the palm
      - {type: R, a: 0.6, range: [0, pi]}
      - {type: R, a: 0.4, range: [0, pi/2]}
  - name: finger 4
    base: {origin: [0, 0, 0], x: [0, -1, 0], z: [0, 0, 1]}
    mirror: true
    joints: *spread
shared_inputs:
  - [[2, 0], [3, 0]]    # the spread joints of fingers 3 and 4: one servo
