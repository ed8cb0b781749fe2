"""resend.Resend: when the reference node sends its trajectory again, without ROS."""

from arm_control.runtime import resend


def polls(r, counts):
    """Poll `r` with each (subscribers, publishers); give the (again, step_back) of each."""
    return [r.poll(*c) for c in counts]


def test_a_subscriber_that_joins_gets_the_trajectory_twice():
    """At the poll that counts it and the next one; nothing while the count holds or falls."""
    r = resend.Resend()
    assert polls(r, [(1, 1), (1, 1), (1, 1), (0, 1), (2, 1), (2, 1), (2, 1)]) == [
        (True, False), (True, False), (False, False), (False, False),
        (True, False), (True, False), (False, False)]


def test_another_publisher_makes_it_step_back_until_it_publishes_its_own_again():
    """
    Step back once another publisher is counted: no repeat for joiners, even after it left.

    The poll that counts the publisher steps back (once), also when a subscriber joins at that
    same poll; its own publication lifts it, and another publisher still there steps it back
    again.
    """
    r = resend.Resend()
    assert polls(r, [(1, 1), (1, 1)]) == [(True, False), (True, False)]
    assert polls(r, [(2, 2), (3, 2), (3, 1), (4, 1), (4, 1)]) == [
        (False, True), (False, False), (False, False), (False, False), (False, False)]
    r.published()                               # a parameter changed: its own reference
    assert r.poll(5, 1) == (True, False) and not r.stepped_back
    r.published()
    assert polls(r, [(5, 2), (6, 2)]) == [(False, True), (False, False)]
