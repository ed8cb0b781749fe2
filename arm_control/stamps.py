"""builtin_interfaces Time and Duration as the package's time: integer nanoseconds."""

NS = 1_000_000_000      # nanoseconds in a second


def ns(stamp):
    """Nanoseconds of a Time or Duration (anything with sec and nanosec: a message of rclpy's
    or of rosbags')."""
    return stamp.sec * NS + stamp.nanosec


def split(t_ns):
    """(sec, nanosec) of t_ns nanoseconds, nanosec in [0, 1e9) as a Time's fields are."""
    return divmod(t_ns, NS)
