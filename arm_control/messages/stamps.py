"""builtin_interfaces Time and Duration as the package's time: integer nanoseconds."""

NS = 1_000_000_000      # nanoseconds in a second


def ns(stamp):
    """
    Give the nanoseconds of a Time or Duration.

    Parameters
    ----------
    stamp : builtin_interfaces.msg.Time or builtin_interfaces.msg.Duration
        Anything with integer fields sec (s) and nanosec (ns): a message of rclpy's or of
        rosbags'.

    Returns
    -------
    int
        sec * 1e9 + nanosec (ns).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> ns(SimpleNamespace(sec=2, nanosec=500))
    2000000500

    """
    return stamp.sec * NS + stamp.nanosec


def split(t_ns):
    """
    Split t_ns nanoseconds into a Time's (sec, nanosec).

    Parameters
    ----------
    t_ns : int
        A time (ns).

    Returns
    -------
    sec : int
        Whole seconds (s), floor(t_ns / 1e9).
    nanosec : int
        The rest (ns), in [0, 1e9) as a Time's field is.

    Examples
    --------
    >>> split(2_000_000_500)
    (2, 500)
    >>> split(-1)
    (-1, 999999999)

    """
    return divmod(t_ns, NS)
