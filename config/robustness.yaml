# What `arm-control robustness` draws for each scenario: the plant's parameters the controller's
# model does not know (docs/robustness-study.md). Every key is optional; a value is a number,
# {uniform: [low, high]} or {normal: [mean, std]}; a per-joint key takes one for every joint or a
# list of one per joint. Made for the 6-DOF arm, ur5_like.
mass_scale: {uniform: [0.8, 1.2]}         # the links' masses and inertias times this
payload: {uniform: [0.0, 0.2]}            # kg at the last link
viscous: {uniform: [0.8, 1.25]}           # each joint's damping times this (per joint)
coulomb: {uniform: [0.0, 0.005]}          # N m (per joint)
position_noise: {uniform: [0.0, 1.0e-4]}  # rad, the encoders' noise
initial_position: {normal: [0.0, 0.01]}   # rad from the arm's initial position (per joint)
constraints:        # the FollowJointTrajectory tolerances each scenario is scored on
  trajectory: 0.25                  # rad, each joint's |e| before the reference's end
  goal: 0.0                         # rad, each joint's |e| from the end on (0: none)
  stopped_velocity_tolerance: 0.0   # rad/s, each joint's |e'| from the end on (0: none)
