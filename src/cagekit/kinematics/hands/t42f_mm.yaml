# The Yale OpenHand Model T42 in physical units (metres, N m), fully actuated: the geometry of the
# dissertation's planning experiments (Bircher et al., ICRA 2019; Bircher 2022, chapter on energy-gradient
# graphs), with one position-controlled back-drivable motor per joint.  The real T42 drives each finger
# with one tendon (under-actuated); this file keeps one motor per joint, and the planning example
# (cagekit.planning.example) closes both joints of a finger together, one closing parameter per finger:
# the dissertation's "10 x 10 inputs over two actuators".
#
# Dimensions and where they come from (T42 CAD of the Yale OpenHand Project, Ma & Dollar, "Yale OpenHand
# Project: Optimizing Open-Source Hand Designs for Ease of Fabrication and Adoption", IEEE RAM 24(1), 2017;
# github.com/grablab/openhand-hardware, folder "model t42/step", SolidWorks STEP exports of 2015-02-27,
# millimetres, pivot-pivot finger; numbers read off the exported geometry):
# * proximal link 62.5 mm, joint axis to joint axis: finger_pp_torsion_A_t42.STEP has its two joint axes
#   (centres of the 9 mm-radius knuckle roundings) at z = 0 and z = -62.5.  Cross-check: the T42 Gazebo
#   model of Sintov et al. (github.com/avishais/gazebo_adaptive_hand_simulator, urdf/hand_T42.xacro; also
#   avishais/ROShand) puts the distal joint 62.551 mm from the proximal one.
# * distal link 37.5 mm, joint axis to the axis of the rounded fingertip: finger_pp_B_t42.STEP has its joint
#   axis at z = 0 and the fingertip rounded about an axis parallel to it at z = -37.5 (y = 1.475); the tip
#   surface itself reaches about 43.5 mm from the joint.  62.5 / 37.5 is the 0.63 / 0.37 split of
#   the documentation (The model, Spatial hands) (and of builtin:t42f) on a 100 mm finger.
# * proximal pivots 60 mm apart (palm_width 0.060): the finger mount c1_t42.STEP, which is modelled in hand
#   coordinates (it fits the notches of the top plate a1_p_t42.STEP, centred on the hand axis, to 0.075 mm),
#   has its 6.5 mm pivot bore coaxial with its 9 mm-radius ear roundings 30.000 mm from the hand axis, and
#   one copy sits in each of the plate's two opposed notches: 2 x 30 mm.  (Sintov et al.'s xacro uses
#   52 mm, flagged "not sure" by its author.)  The assembly file itself is binary, so this rests on the
#   part-to-plate fit: 59.7 mm if the mount sat against the notch's inner end instead (see docs/t42.md).
# * proximal joint from 60 degrees (open: the fingers splay 30 degrees outward from straight up, so the
#   27 mm cylinder fits between them) to 180 degrees, distal joint 0 to 90 degrees relative: modelling
#   choices, not hardware stops (Sintov et al.'s model limits: proximal 0 to 3.0 rad, distal 0 to 1.57 rad).
# Torque: 0.5 N m per joint (a nominal servo torque; only ratios of torques shape the gradients).
name: t42f_mm
units: {length: m, torque: N m}
palm_width: 0.060
finger:
  joints:
    - {type: R, length: 0.0625, range: [1.0471975511965976, 3.141592653589793], torque: 0.5}
    - {type: R, length: 0.0375, range: [0.0, 1.5707963267948966], torque: 0.5}
