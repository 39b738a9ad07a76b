# H2, one of the dissertation's new designs (docs: The model, Spatial hands: fingers 1-4 = P 0 pi/2 0.5 0; R 0.5 0 0 0).
# The palm links (a swivel arm under the palm, a slider running in it) are marked collide: false: they
# move the finger but are part of the palm, which objects rest on.
# Four fingers on the sides of a square palm, each a slider that runs along the palm toward the centre
# (the proximal prismatic joint is part of the palm: range [0, 0.5], the palm half-width, the documentation (Planar design study))
# carrying one revolute link.  Placement: bases at the middle of the four palm edges (+-0.5 on x and y),
# opposite fingers facing each other; frame 0 has z along the slide (toward the centre) and x up, so the
# link stands up at 0 and closes toward the centre (range [-pi/2, pi/2]: from flat outward to flat
# across).  Rack-and-pinion sliders: transmission 1 / 0.15.
kind: spatial
name: h2
description: "H2 (new design), 8 actuators; four slider-and-link fingers on the edges of a square palm."
palm: [0.5, 0.5]
link_radius: 0.08          # capsule links (about a 16 %-of-finger-length wide finger)
fingers:
  - name: finger 1
    base: {origin: [0.5, 0, 0], x: [0, 0, 1], z: [-1, 0, 0]}
    joints: &slide
      - {type: P, alpha: pi/2, d: 0.5, range: [0, 0.5], collide: false}   # slider in the palm
      - {type: R, a: 0.5, range: [-pi/2, pi/2]}
  - name: finger 2
    base: {origin: [-0.5, 0, 0], x: [0, 0, 1], z: [1, 0, 0]}
    joints: *slide
  - name: finger 3
    base: {origin: [0, 0.5, 0], x: [0, 0, 1], z: [0, -1, 0]}
    joints: *slide
  - name: finger 4
    base: {origin: [0, -0.5, 0], x: [0, 0, 1], z: [0, 1, 0]}
    joints: *slide
