"""Stamps as integer nanoseconds."""

from types import SimpleNamespace

from arm_control.messages import stamps


def test_split_and_ns_are_inverse_with_nanosec_below_one_second():
    for t_ns in (0, 1, 999_999_999, 1_000_000_000, 1_234_567_890_123):
        sec, nanosec = stamps.split(t_ns)
        assert 0 <= nanosec < 1_000_000_000
        assert stamps.ns(SimpleNamespace(sec=sec, nanosec=nanosec)) == t_ns
    assert stamps.split(2_500_000_000) == (2, 500_000_000)
