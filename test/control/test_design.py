import re
import subprocess
import sys

import numpy as np
import pytest

from arm_control.configure import builders
from arm_control.control import ctc_design, design
from arm_control.params import declarations, schema
from arm_control.control.design import UnstableDesign

JP = (0.0263, 0.0236)   # the source's section 7.2
SOURCE_K = [[36, 0, 13, 0], [0, 36, 0, 13]]   # the source's section 7.3


def numbers(text):
    """Every number written in `text`."""
    return [float(v) for v in re.findall(r'[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?', text)]


def closed_loop(K):
    """Build A - B K of the double integrator of eq. 46 from its definition."""
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), np.zeros((2, 2))]])
    B = np.vstack([np.zeros((2, 2)), np.eye(2)])
    return A - B @ np.asarray(K)


def test_pd_gains_of_the_source():
    """Eq. 38 with zeta = 1, wn = 12, B = 0, K = 1 gives the source's Kp and Kd."""
    Kp, Kd = design.pd_gains(1, 12, JP, B=0, K=1)
    np.testing.assert_allclose(Kp, [3.7872, 3.3984], rtol=0, atol=1e-12)
    np.testing.assert_allclose(Kd, [0.6312, 0.5664], rtol=0, atol=1e-12)


@pytest.mark.parametrize('zeta, wn, B, K', [(1.0, 12.0, 0.0, 1.0), (0.7, 5.0, 0.01, 2.0),
                                            ((0.5, 2.0), (3.0, 20.0), 0.002, 0.5)])
def test_pd_gains_place_the_joint_poles(zeta, wn, B, K):
    """Jp s^2 + (B + K Kd) s + K Kp has the roots of s^2 + 2 zeta wn s + wn^2 on each joint."""
    Kp, Kd = design.pd_gains(zeta, wn, JP, B=B, K=K)
    zeta, wn = np.broadcast_to(zeta, 2), np.broadcast_to(wn, 2)
    for i in range(2):
        got = np.sort_complex(np.roots([JP[i], B + K * Kd[i], K * Kp[i]]))
        want = np.sort_complex(np.roots([1, 2 * zeta[i] * wn[i], wn[i]**2]))
        np.testing.assert_allclose(got, want, rtol=1e-6)
        np.testing.assert_allclose(
            np.sort_complex(design.independent_joint_poles(Kp, Kd, JP, B, K)[i]), want,
            rtol=1e-6)


@pytest.mark.parametrize('kwargs, name', [
    (dict(zeta=1, wn=0, Jp=JP), 'wn'), (dict(zeta=1, wn=-12, Jp=JP), 'wn'),
    (dict(zeta=1, wn=(12, 0), Jp=JP), 'wn'), (dict(zeta=0, wn=12, Jp=JP), 'zeta'),
    (dict(zeta=1, wn=12, Jp=(0.0263, -0.01)), 'Jp'), (dict(zeta=1, wn=12, Jp=JP, K=0), 'K'),
])
def test_pd_gains_refuses_non_positive_inputs(kwargs, name):
    """pd_gains raises ValueError naming zeta, wn, Jp or K when one is not positive."""
    with pytest.raises(ValueError, match=rf'\b{name}\b'):
        design.pd_gains(**kwargs)


def test_ctc_state_feedback_of_the_source():
    """
    Give the source's K exactly from the double integrator's poles (-4, -4, -9, -9).

    -4 and -9 on each joint.
    """
    K = ctc_design.ctc_state_feedback([-4, -4, -9, -9])
    np.testing.assert_array_equal(K, SOURCE_K)


def test_ctc_state_feedback_per_joint_agrees_with_place():
    """Ackermann's formula joint by joint (eq. 48) gives the same K as control.place."""
    np.testing.assert_allclose(ctc_design.ctc_state_feedback_per_joint([[-4, -9], [-4, -9]]),
                               SOURCE_K, rtol=0, atol=1e-9)


PAIRS = [(-4.0, -9.0), (-8.0, -16.0), (-1.0, -30.0), (-2 + 3j, -2 - 3j),
         (-0.5 + 0.1j, -0.5 - 0.1j)]


@pytest.mark.parametrize('n', [1, 2, 3, 6])
@pytest.mark.parametrize('pair', PAIRS)
def test_per_joint_closed_form_agrees_with_place(n, pair):
    """
    Match control.place with the closed form of one pair of poles given n times.

    Kp = p1 p2, Kd = -(p1 + p2) on each joint is control.place's K (to 1e-12 of its largest
    gain), in any order of the poles.
    """
    import control
    poles = [pair[0]] * n + [pair[1]] * n
    A, B = ctc_design.double_integrator(n)
    placed = np.real(control.place(A, B, poles))
    for given in (poles, poles[::-1], list(pair) * n):
        K = ctc_design.ctc_state_feedback(given)
        np.testing.assert_allclose(K, placed, rtol=0, atol=1e-12 * np.max(np.abs(placed)))
        assert np.isrealobj(K) and K.shape == (n, 2 * n)


@pytest.mark.parametrize('poles', [
    [-1.0, -2.0, -3.0, -5.0], [-4.0, -4.0, -4.0, -9.0], [-4.0, -4.0, -5.0, -9.0], [-4.0, -4.0],
    [-1 + 1j, -1 + 1j, -2 + 1j, -2 + 1j], [-1 + 1j, -1 + 1j, -1, -1],
    [-4.0, -9.0, -9.0, -9.0, -4.0, -1.0]])
def test_per_joint_closed_form_only_for_one_pair_n_times(poles):
    """
    Leave to control.place the poles that are not one pair given n times.

    Distinct, a pole more often than the others, a pair that is not conjugate: no closed form.
    """
    assert ctc_design.per_joint_gains(np.asarray(poles)) is None


def test_designing_never_imports_python_control():
    """
    Design all four laws without importing python-control, distinct CTC poles included.

    CTC's K of the defaults is in closed form; distinct poles are placed by control.place in a
    process of its own (`placement`): the 2 s and 100 MB of its import never enter this one.
    """
    code = ('import sys; from arm_control.params import schema, declarations; '
            'from arm_control.configure import validation; '
            'specs = declarations.CONTROLLER; p = schema.defaults(specs); '
            'validation.validate(specs, p); print("control" in sys.modules, end=" "); '
            'validation.validate(specs, p.replace({"ctc.poles": [-1.0, -2.0, -3.0, -5.0]})); '
            'print("control" in sys.modules)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    assert out.split() == ['False', 'False']


POLE_SETS = [
    [-1.0, -2.0, -3.0, -5.0],
    [-6.0, -6.0, -7.0, -7.0],
    [-0.5, -20.0, -3.0, -7.0],
    [-2 + 3j, -2 - 3j, -5 + 1j, -5 - 1j],
]


@pytest.mark.parametrize('poles', POLE_SETS)
def test_ctc_state_feedback_places_poles(poles):
    """A - B K has the requested eigenvalues, K in closed form or from control.place."""
    K = ctc_design.ctc_state_feedback(poles)
    assert K.shape == (2, 4)
    assert np.isrealobj(K)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(closed_loop(K))),
                               np.sort_complex(np.asarray(poles, complex)), rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize('poles', POLE_SETS)
def test_ctc_state_feedback_per_joint_places_poles(poles):
    """A - B K has the requested eigenvalues with K from Ackermann's formula per joint."""
    K = ctc_design.ctc_state_feedback_per_joint([poles[:2], poles[2:]])
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(closed_loop(K))),
                               np.sort_complex(np.asarray(poles, complex)), rtol=1e-6, atol=1e-8)
    # one joint's gains do not act on the other joint's error
    np.testing.assert_array_equal(K[[0, 0, 1, 1], [1, 3, 0, 2]], 0)


def test_ctc_poles_with_the_source_integral_gain_are_stable():
    """With Ki = 0.6 the outer loop and its integrator have all poles in the left half-plane."""
    poles = ctc_design.ctc_poles(SOURCE_K, 0.6)
    assert len(poles) == 6
    assert np.all(np.real(poles) < 0)
    # per joint eps''' = -13 eps'' - 36 eps' - 0.6 eps: s^3 + 13 s^2 + 36 s + 0.6, twice
    want = np.sort_complex(np.repeat(np.roots([1, 13, 36, 0.6]), 2))
    np.testing.assert_allclose(np.sort_complex(poles), want, rtol=1e-6, atol=1e-9)
    design.check_stable(poles, 'CTC')


def test_ctc_with_the_literal_sign_of_eq_47_is_unstable():
    """Ki = -0.6 (u = -K x + Ki eps read literally) is refused, naming the positive pole."""
    poles = ctc_design.ctc_poles(SOURCE_K, -0.6)
    positive = np.roots([1, 13, 36, -0.6])
    positive = positive[np.real(positive) > 0].real
    assert len(positive) == 1
    with pytest.raises(UnstableDesign) as err:
        design.check_stable(poles, 'CTC with its integrator')
    assert 'CTC with its integrator' in str(err.value)
    written = numbers(str(err.value))
    assert any(abs(v - positive[0]) < 1e-3 * positive[0] for v in written)
    assert not any(v < 0 for v in written)    # only the offending poles are listed


@pytest.mark.parametrize('poles, bad', [
    ([-4, -4, 0, -9], 0.0), ([-4, -4, 1.5, -9], 1.5), ([-4, 2.5, -9, -9], 2.5),
    ([-4, -4, 0.5 + 2j, 0.5 - 2j], 0.5),
])
def test_ctc_state_feedback_refuses_unstable_poles(poles, bad):
    """Requested poles with non-negative real part raise UnstableDesign naming them."""
    with pytest.raises(UnstableDesign) as err:
        ctc_design.ctc_state_feedback(poles)
    assert any(abs(v - bad) < 1e-9 for v in numbers(str(err.value)))
    with pytest.raises(UnstableDesign):
        ctc_design.ctc_state_feedback_per_joint([poles[:2], poles[2:]])


@pytest.mark.parametrize('poles', [[-4, -4, -9], [-4, -4, -9, -9, -1], [-4]])
def test_ctc_state_feedback_refuses_wrong_pole_count(poles):
    """A pole count that is not the double integrator's order 4 is refused, naming the count."""
    with pytest.raises(ValueError, match='pole') as err:
        ctc_design.ctc_state_feedback(poles)
    assert not isinstance(err.value, UnstableDesign)
    assert str(len(poles)) in str(err.value)


def test_unstable_design_is_a_value_error():
    """Raise UnstableDesign as a ValueError, so callers refusing bad values catch it."""
    assert issubclass(UnstableDesign, ValueError)


def test_check_stable_accepts_left_half_plane():
    """check_stable returns stable poles unchanged."""
    poles = np.array([-1.0, -2 + 1j, -2 - 1j])
    np.testing.assert_array_equal(design.check_stable(poles, 'x'), poles)


def controller_params(**changes):
    """Give the default controller parameters with some changed."""
    return schema.defaults(declarations.CONTROLLER).replace(changes)


def routh_bound(joint, wn=12.0):
    """Ki above which Jp s^3 + Kd s^2 + Kp s + Ki is unstable: Kd Kp / Jp (B = 0, K = 1)."""
    Jp = JP[joint]
    Kp, Kd = Jp * wn**2, 2 * wn * Jp
    return Kd * Kp / Jp


@pytest.mark.parametrize('joint', [0, 1])
def test_pid_integral_gain_below_routh_bound_is_accepted(joint):
    """A PID Ki just below Kd Kp / Jp builds a law."""
    ki = [4.0, 4.0]
    ki[joint] = 0.98 * routh_bound(joint)
    law = builders.build_law(controller_params(**{'type': 'pid', 'pid.ki': ki}), None)
    np.testing.assert_allclose(law.Ki, ki)


@pytest.mark.parametrize('joint', [0, 1])
def test_pid_integral_gain_above_routh_bound_is_refused(joint):
    """A PID Ki just above Kd Kp / Jp raises UnstableDesign naming the joint and its poles."""
    ki = [4.0, 4.0]
    ki[joint] = 1.02 * routh_bound(joint)
    with pytest.raises(UnstableDesign) as err:
        builders.build_law(controller_params(**{'type': 'pid', 'pid.ki': ki}), None)
    message = str(err.value)
    assert f'joint {joint + 1}' in message
    assert f'joint {2 - joint}' not in message
    Kp, Kd = JP[joint] * 144, 24 * JP[joint]
    roots = np.roots([JP[joint], Kd, Kp, ki[joint]])
    unstable = roots[np.real(roots) >= 0]
    assert len(unstable) == 2
    assert any(abs(v - unstable[0].real) < 1e-3 * unstable[0].real for v in numbers(message))


def test_ctc_integral_gain_above_routh_bound_is_refused():
    """A CTC Ki above Kd Kp = 13 * 36 makes s^3 + 13 s^2 + 36 s + Ki unstable: refused."""
    with pytest.raises(UnstableDesign, match='pole'):
        builders.build_law(controller_params(**{'type': 'ctc', 'ctc.ki': [0.6, 480.0]}), None)
    builders.build_law(controller_params(**{'type': 'ctc', 'ctc.ki': [0.6, 460.0]}), None)


def test_ctc_unstable_poles_are_refused_by_build_law():
    """builders.build_law refuses a ctc pole set with a non-negative pole, naming it."""
    with pytest.raises(UnstableDesign) as err:
        builders.build_law(controller_params(**{'type': 'ctc',
                                                'ctc.poles': [-4.0, -4.0, 3.0, -9.0]}), None)
    assert 3.0 in numbers(str(err.value))


def test_ctc_without_integral_gain_is_stable_and_accepted():
    """Ki = 0 (no integrator) leaves the placed poles; build_law accepts it."""
    K = ctc_design.ctc_state_feedback([-4, -4, -9, -9])
    np.testing.assert_allclose(np.sort(ctc_design.ctc_poles(K, 0.0).real), [-9, -9, -4, -4],
                               atol=1e-6)
    p = schema.defaults(declarations.CONTROLLER)
    builders.build_law(p.replace({'type': 'ctc', 'ctc.ki': [0.0, 0.6]}), builders.build_model(p))
