"""rclpy nodes over the core: they convert messages and parameters, the core does the rest."""
