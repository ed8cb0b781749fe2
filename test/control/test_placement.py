"""placement.Placer: control.place in a process of its own."""

import os
import signal

import numpy as np
import pytest

from arm_control.control import ctc_design, placement


@pytest.fixture(scope='module')
def control():
    """python-control, imported by the tests that compare with it: not at every collection."""
    import control
    return control


@pytest.fixture(scope='module')
def placer():
    """One child for the comparisons: each child's start imports python-control (1 to 2 s)."""
    placer = placement.Placer()
    yield placer
    placer.close()


@pytest.mark.parametrize('poles', [[-4.0, -5.0, -9.0, -10.0], [-0.5, -20.0, -3.0, -7.0],
                                   [-2 + 3j, -2 - 3j, -5 + 1j, -5 - 1j],
                                   [-8.0 - 0.2 * i for i in range(6)] +
                                   [-16.0 - 0.2 * i for i in range(6)]])
def test_the_child_places_as_control_place_does(placer, control, poles):
    """The same K to the last bit, real and complex poles, on 2 and 6 joints."""
    A, B = ctc_design.double_integrator(len(poles) // 2)
    assert np.array_equal(placer(A, B, poles), np.real(control.place(A, B, poles)))


def test_what_control_place_refuses_is_refused_and_a_dead_child_replaced(control):
    """control.place's ValueError comes back as one; a child killed is started again."""
    placer = placement.Placer()
    A, B = ctc_design.double_integrator(2)
    try:
        with pytest.raises(ValueError, match='repeated more than rank'):
            placer(A, B, [-4.0, -4.0, -4.0, -9.0])
        first = placer._child.pid
        os.kill(first, signal.SIGKILL)
        placer._child.wait()
        K = placer(A, B, [-4.0, -5.0, -9.0, -10.0])
        assert placer._child.pid != first
        assert np.array_equal(K, np.real(control.place(A, B, [-4.0, -5.0, -9.0, -10.0])))
    finally:
        placer.close()
    assert placer._child is None
