# Yale OpenHand Model Q, fully actuated (docs: The model, Spatial hands: fingers 1, 2 = R 0.6; R 0.4; fingers 3, 4 =
# The palm links (a swivel arm under the palm, a slider running in it) are marked collide: false: they
# move the finger but are part of the palm, which objects rest on.
# R 0.25 pi/2 0 0; R 0.6; R 0.4).  Source: Yale OpenHand Model Q (four fingers on a square palm: one
# opposed pair fixed, one opposed pair on spread joints).  Placement: fingers 1 and 2 face each other
# along x with bases at x = +-0.25; the 0.25 link of fingers 3 and 4 is the palm radius: joint 1 turns
# about the palm normal at the palm centre, so their flexion bases sit on the circle of radius 0.25,
# finger 3 at -90 degrees (y = -0.25) facing finger 4 (its mirror image, at +90 degrees); the spread
# range is +-30 degrees about that opposed position (open stop at -30).
kind: spatial
name: model_qf
description: "Yale OpenHand Model Q, fully actuated (10 actuators); two opposed pairs, one on spread joints."
palm: [0.35, 0.35]
link_radius: 0.08          # capsule links (about a 16 %-of-finger-length wide finger)
fingers:
  - name: finger 1
    base: {origin: [0.25, 0, 0], x: [1, 0, 0], z: [0, -1, 0]}
    joints: &flex
      - {type: R, a: 0.6, range: [0, pi]}
      - {type: R, a: 0.4, range: [0, pi/2]}
  - name: finger 2
    base: {origin: [-0.25, 0, 0], x: [-1, 0, 0], z: [0, 1, 0]}
    joints: *flex
  - name: finger 3
    base: {origin: [0, 0, 0], x: [0, -1, 0], z: [0, 0, 1]}
    joints: &spread
      - {type: R, a: 0.25, alpha: pi/2, range: [-pi/6, pi/6], collide: false}   # swivel under the palm
      - {type: R, a: 0.6, range: [0, pi]}
      - {type: R, a: 0.4, range: [0, pi/2]}
  - name: finger 4
    base: {origin: [0, 0, 0], x: [0, -1, 0], z: [0, 0, 1]}
    mirror: true
    joints: *spread
