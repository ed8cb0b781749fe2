"""
What the nodes do at run time, without rclpy, so that it is tested without ROS.

Layer 5: imports the layers below. `tracking` is the controller's stream of states and
trajectories and its law at each state, `stepping` the plant's lockstep and realtime modes,
`diagnostics` (with `diagnostic_windows`) what each node reports on /diagnostics, `resend` when
the reference node sends its trajectory again, `duplicates` the messages the recorder gets
twice.
"""
