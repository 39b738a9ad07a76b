# Yale OpenHand Model O, fully actuated (docs: The model, Spatial hands: fingers 1, 2 = R 0.403 pi/2 0 0; R 0.63;
# R 0.37; finger 3 = R 0.63; R 0.37).  Source: Ma & Dollar; the Model O is the open-source
# three-finger hand in the style of the Barrett / iRobot-Harvard-Yale hands: finger 3 fixed, fingers
# 1 and 2 rotating about the palm normal from beside each other (opposing finger 3) to facing each other.
# The palm links (a swivel arm under the palm, a slider running in it) are marked collide: false: they
# move the finger but are part of the palm, which objects rest on.  Placement: the 0.403 link of fingers 1 and 2 is read as the palm radius: their joint 1 turns about the
# palm normal at the palm centre and carries the finger's flexion base around the circle of radius 0.403
# on which finger 3 also sits (at angle 0, facing the centre).  Finger 1's mount runs from 210 degrees
# (beside finger 2, both opposing finger 3) to 270 degrees (facing finger 2 across the palm); finger 2
# is its mirror image (150 to 90 degrees).  Every finger flexes in the vertical plane through the palm
# centre: flexion 0 lies flat pointing outward, pi swept across the palm.  (The real hand couples the
# two spread rotations through one actuator; here each has its own, keeping fingers independent.)
kind: spatial
name: model_of
description: "Yale OpenHand Model O, fully actuated (8 actuators); spread fingers 1, 2 oppose finger 3."
palm: [0.45, 0.45]
link_radius: 0.08          # capsule links (about a 16 %-of-finger-length wide finger)
fingers:
  - name: finger 1
    base: {origin: [0, 0, 0], x: [-0.8660254037844386, -0.5, 0], z: [0, 0, 1]}
    joints: &spread
      - {type: R, a: 0.403, alpha: pi/2, range: [0, pi/3], collide: false}   # swivel under the palm
      - {type: R, a: 0.63, range: [0, pi]}
      - {type: R, a: 0.37, range: [0, pi/2]}
  - name: finger 2
    base: {origin: [0, 0, 0], x: [-0.8660254037844386, -0.5, 0], z: [0, 0, 1]}
    mirror: true
    joints: *spread
  - name: finger 3
    base: {origin: [0.403, 0, 0], x: [1, 0, 0], z: [0, -1, 0]}
    joints:
      - {type: R, a: 0.63, range: [0, pi]}
      - {type: R, a: 0.37, range: [0, pi/2]}
