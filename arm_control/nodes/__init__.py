"""
The rclpy nodes over the core: they convert messages and parameters, the core does the rest.

Layer 8, the only one that imports rclpy: the plant, controller, reference and recorder nodes,
the demo that runs them in one process, and what they share (`convert`, `ros_params`,
`param_service`, `reporter`, `logs`, `spin`, `stop`).
"""
