"""
What the arm is to follow: q_d(t), q_d'(t), q_d''(t).

Layer 1: imports `model` only. `sample` is the reference at one instant and the checks every
reference applies, `signals` the step and the sine, `trajectory` a JointTrajectory sampled by
joint_trajectory_controller's rules.
"""
