# Wonik (SimLab) Allegro Hand, right hand, 16 actuators (docs: The model, Spatial hands: fingers 1-3 = R 0 pi/2 0 0;
# R 0.54; R 0.384; R 0.387; thumb = R 0.621 0 0 0; R 0 -pi/2 0 0; R 0.514; R 0.387).  Lengths are in
# units of 100 mm (0.54 = the 54 mm proximal link).
# Source checked: SimLab allegro_hand_description_right.urdf (github.com/simlabrobotics/allegro_hand_ros,
# allegro_hand_description/).  From it: finger bases (index / middle / ring joint 0 at y = +0.0435 / 0 /
# -0.0435 m of the URDF, splayed by -5 / 0 / +5 degrees), the joint limits (fingers: [-0.47, 0.47],
# [-0.196, 1.61], [-0.174, 1.709], [-0.227, 1.618]; thumb: [0.263, 1.396], [-0.105, 1.163],
# [-0.189, 1.644], [-0.162, 1.719]) and the thumb base (URDF joint 12 at the middle of the palm's
# length, on the index side).  The table's finger links match the URDF (54, 38.4 and 26.7 + 12 mm tip
# radius = 38.7 mm); differences, kept as in the table: the URDF has 16.4 mm between the first two
# finger axes (the table: 0), its joint 0 turns about the finger's own axis (the table: about the palm
# normal, a spread), its thumb joints 12 and 13 are perpendicular (the table: parallel, 0.621 apart) and
# its thumb tip is 42.3 + 12 = 54.3 mm (the table: 38.7).  See tests/spatial/test_library.py.
# Hand frame: the URDF's palm normal (x) is z here, its finger direction (z) is x, its y is -y; origin at
# the palm's centre; knuckles on the palm plane at its top edge (x = 0.46 / 0.48 / 0.46).  The thumb's
# frame 0 has z along -x (the palm's long axis, as the URDF's joint 12 axis), so joint 1 raises the thumb
# from beside the palm (-y) up in front of it, and its flexion curls it toward the fingers (+x).
kind: spatial
name: allegro
description: "Wonik Allegro Hand (right), 16 actuators; three fingers and an opposable thumb."
palm: [0.475, 0.565]
link_radius: 0.1           # capsule links: the URDF collision boxes are 19.6 x 27.5 mm, the tips 12 mm spheres
fingers:
  - name: index
    base: {origin: [0.4596, -0.435, 0], x: [0.9961946980917455, -0.08715574274765817, 0], z: [0, 0, 1]}
    joints: &finger
      - {type: R, alpha: pi/2, range: [-0.47, 0.47]}
      - {type: R, a: 0.54, range: [-0.196, 1.61]}
      - {type: R, a: 0.384, range: [-0.174, 1.709]}
      - {type: R, a: 0.387, range: [-0.227, 1.618]}
  - name: middle
    base: {origin: [0.482, 0, 0], x: [1, 0, 0], z: [0, 0, 1]}
    joints: *finger
  - name: ring
    base: {origin: [0.4596, 0.435, 0], x: [0.9961946980917455, 0.08715574274765817, 0], z: [0, 0, 1]}
    joints: *finger
  - name: thumb
    base: {origin: [0.015, -0.193, 0], x: [0, -1, 0], z: [-1, 0, 0]}
    joints:
      - {type: R, a: 0.621, range: [0.263, 1.396]}
      - {type: R, alpha: -pi/2, range: [-0.105, 1.163]}
      - {type: R, a: 0.514, range: [-0.189, 1.644]}
      - {type: R, a: 0.387, range: [-0.162, 1.719]}
