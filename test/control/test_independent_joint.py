import numpy as np
import pytest

from arm_control.configure import builders
from arm_control.control import computed_torque, independent_joint
from arm_control.params import declarations, schema
from arm_control.control.integral import ANTIWINDUP
from arm_control.reference.sample import Sample
from arm_control.model.closed_form import ArmModel

KP, KD = np.array([3.7872, 3.3984]), np.array([0.6312, 0.5664])
K_SOURCE = np.array([[36.0, 0, 13, 0], [0, 36, 0, 13]])
MODEL = ArmModel(L=(0.12, 0.09), m=(0.2, 0.3), I=(0.01, 0.02), b=(0.2, 0.1), fc=(0.05, 0.03),
                 lc=(0.05, 0.04))


def random_cases(n, seed):
    """Draw n random (q, dq, reference) triples."""
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2),
             Sample(*(rng.uniform(-2, 2, 2) for _ in range(3)))) for _ in range(n)]


def test_pd_is_kd_de_plus_kp_e():
    """PD gives Kd e' + Kp e with e = q_d - q for random states."""
    law = independent_joint.PD(KP, KD)
    for k, (q, dq, ref) in enumerate(random_cases(50, 1)):
        np.testing.assert_allclose(law.update(0.01 * k, q, dq, ref),
                                   KD * (ref.dq - dq) + KP * (ref.q - q), rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize('model', [ArmModel(), MODEL], ids=['default', 'other'])
def test_pdg_is_pd_plus_gravity(model):
    """PD+G gives the PD torque plus G(q) of its model, eq. 40."""
    pd, pdg = independent_joint.PD(KP, KD), independent_joint.PDG(KP, KD, model)
    for k, (q, dq, ref) in enumerate(random_cases(50, 2)):
        np.testing.assert_allclose(pdg.update(0.01 * k, q, dq, ref),
                                   pd.update(0.01 * k, q, dq, ref) + model.G(q), rtol=1e-13,
                                   atol=1e-15)


def test_pdg_at_rest_on_reference_holds_the_arm():
    """On the reference at rest PD+G commands exactly the torque that keeps the arm still."""
    law = independent_joint.PDG(KP, KD, MODEL)
    q = np.array([0.7, -0.3])
    tau = law.update(0.0, q, np.zeros(2), Sample(q.copy(), np.zeros(2), np.zeros(2)))
    np.testing.assert_allclose(MODEL.forward_dynamics(q, np.zeros(2), tau), 0, atol=1e-12)


@pytest.mark.parametrize('Ki', [0.0, 0.6, (0.3, 2.0)])
def test_ctc_linearizes_to_double_integrator(Ki):
    """With the plant's own model, CTC's torque gives e'' = u = -K x - Ki eps (eq. 44)."""
    law = computed_torque.CTC(MODEL, K_SOURCE, np.broadcast_to(Ki, 2), tau_max=1e6)
    law.reset()
    eps = np.zeros(2)
    times = [0.0, 0.004, 0.01, 0.013, 0.03]
    for k, (q, dq, ref) in enumerate(random_cases(len(times), 3)):
        t = times[k]
        e, de = ref.q - q, ref.dq - dq
        if k:
            eps = eps + e * (t - times[k - 1])
        tau = law.update(t, q, dq, ref)
        ddq = MODEL.forward_dynamics(q, dq, tau)
        u = -K_SOURCE @ np.concatenate([e, de]) - np.broadcast_to(Ki, 2) * eps
        np.testing.assert_allclose(ref.ddq - ddq, u, rtol=1e-9, atol=1e-9)


def test_ctc_with_zero_error_is_inverse_dynamics_of_reference():
    """On the reference CTC commands D q_d'' + V: the arm follows q_d'' exactly."""
    law = computed_torque.CTC(MODEL, K_SOURCE, [0.6, 0.6], tau_max=1e6)
    q, dq, ddq = np.array([0.2, 0.5]), np.array([-1.0, 0.4]), np.array([0.3, -0.8])
    tau = law.update(0.0, q, dq, Sample(q.copy(), dq.copy(), ddq.copy()))
    np.testing.assert_allclose(MODEL.forward_dynamics(q, dq, tau), ddq, rtol=1e-10, atol=1e-12)


def constant_error_reference():
    """Hold q = q' = 0 against a constant reference: e = (0.2, -0.1), e' = 0."""
    return np.zeros(2), np.zeros(2), Sample(np.array([0.2, -0.1]), np.zeros(2), np.zeros(2))


@pytest.mark.parametrize('antiwindup', ANTIWINDUP)
def test_pid_integrates_error_over_time(antiwindup):
    """Integrate: PID's integral term is Ki times e dt, dt from successive t (unsaturated)."""
    Ki = np.array([0.5, 2.0])
    law = independent_joint.PID(KP, KD, Ki, tau_max=100.0, antiwindup=antiwindup)
    q, dq, ref = constant_error_reference()
    e = ref.q - q
    pd = KD * (ref.dq - dq) + KP * e
    times = [1.0, 1.01, 1.05, 1.3, 2.0]
    for t in times:
        tau = law.update(t, q, dq, ref)
        np.testing.assert_allclose(tau, pd + Ki * e * (t - times[0]), rtol=1e-12, atol=1e-14)


def test_pid_first_update_integrates_nothing_and_reset_clears():
    """The first update after construction or reset() is pure PD; reset() empties the integral."""
    Ki = np.array([0.5, 2.0])
    law = independent_joint.PID(KP, KD, Ki, tau_max=100.0)
    q, dq, ref = constant_error_reference()
    pd = KD * (ref.dq - dq) + KP * (ref.q - q)
    np.testing.assert_allclose(law.update(5.0, q, dq, ref), pd, rtol=1e-14)
    assert not np.allclose(law.update(6.0, q, dq, ref), pd)
    law.reset()
    # after reset the next time is not compared with the old one, even an earlier time
    np.testing.assert_allclose(law.update(0.0, q, dq, ref), pd, rtol=1e-14)
    np.testing.assert_allclose(law.update(0.5, q, dq, ref), pd + Ki * (ref.q - q) * 0.5,
                               rtol=1e-12)


def test_pid_integral_with_varying_error():
    """With a changing error, the integral is the sum of e dt with each step's dt."""
    Ki = np.array([1.0, 3.0])
    law = independent_joint.PID(KP, KD, Ki, tau_max=100.0)
    times = np.array([0.0, 0.1, 0.15, 0.4, 0.41])
    eps, prev = np.zeros(2), None
    for k, (q, dq, ref) in enumerate(random_cases(len(times), 4)):
        e = ref.q - q
        tau = law.update(times[k], q, dq, ref)
        if prev is not None:
            dt = times[k] - times[k - 1]
            # the rectangle rule takes e at one end of the interval: here at its end
            assert not np.allclose(prev * dt, e * dt)
            eps = eps + e * dt
            np.testing.assert_allclose(tau, KD * (ref.dq - dq) + KP * e + Ki * eps, rtol=1e-12,
                                       atol=1e-14)
        prev = e


def make_law(kind, antiwindup, tau_max=1.18):
    """Make a PID or CTC law with the source's gains."""
    if kind == 'pid':
        return independent_joint.PID(KP, KD, [4.0, 4.0], tau_max, antiwindup)
    return computed_torque.CTC(ArmModel(), K_SOURCE, [0.6, 0.6], tau_max, antiwindup)


def integral(law):
    """Give the integrator state of a PID or CTC law."""
    return law.integral.value


# large errors; for CTC of the same sign on both joints, as D couples the joints' torques
LARGE_ERROR = {'pid': np.array([3.0, -3.0]), 'ctc': np.array([3.0, 3.0])}


@pytest.mark.parametrize('kind', ['pid', 'ctc'])
def test_conditional_integration_freezes_while_saturated(kind):
    """Under a large persistent error the integral stays frozen while tau saturates along e."""
    law = make_law(kind, 'conditional_integration')
    q, dq = np.zeros(2), np.zeros(2)
    ref = Sample(LARGE_ERROR[kind], np.zeros(2), np.zeros(2))
    for k in range(2000):
        tau = law.update(k * 1e-3, q, dq, ref)
        assert np.all(np.sign(tau) == np.sign(ref.q - q))
        assert np.all(np.abs(tau) > 1.18)
    np.testing.assert_array_equal(integral(law), 0)
    assert law.integral.frozen == 1999      # every update but the first, which integrates nothing
    law.reset()
    assert law.integral.frozen == 1999      # a count for the diagnostics: reset keeps it


@pytest.mark.parametrize('kind', ['pid', 'ctc'])
def test_no_antiwindup_keeps_integrating(kind):
    """With antiwindup 'none' the integral of a persistent error grows as e t."""
    law = make_law(kind, 'none')
    q, dq = np.zeros(2), np.zeros(2)
    ref = Sample(LARGE_ERROR[kind], np.zeros(2), np.zeros(2))
    for k in range(2001):
        law.update(k * 1e-3, q, dq, ref)
    np.testing.assert_allclose(integral(law), 2.0 * LARGE_ERROR[kind], rtol=1e-9)


@pytest.mark.parametrize('kind', ['pid', 'ctc'])
def test_conditional_integration_integrates_when_unsaturated(kind):
    """A small error that leaves the torque unsaturated is integrated normally."""
    law = make_law(kind, 'conditional_integration', tau_max=100.0)
    q, dq = np.array([0.5, 0.5]), np.zeros(2)
    ref = Sample(np.array([0.51, 0.49]), np.zeros(2), np.zeros(2))
    for k in range(1001):
        law.update(k * 1e-3, q, dq, ref)
    np.testing.assert_allclose(integral(law), [0.01, -0.01], rtol=1e-9)
    assert law.integral.frozen == 0


def test_conditional_integration_integrates_out_of_saturation():
    """Integrating towards the unsaturated range is allowed even while saturated."""
    law = make_law('pid', 'conditional_integration')
    # e = 0.1 but the velocity term drives the torque far negative: tau < -tau_max
    q, dq = np.zeros(2), np.array([20.0, 20.0])
    ref = Sample(np.array([0.1, 0.1]), np.zeros(2), np.zeros(2))
    for k in range(101):
        tau = law.update(k * 1e-3, q, dq, ref)
        assert np.all(tau < -1.18)
    np.testing.assert_allclose(integral(law), [0.01, 0.01], rtol=1e-9)
    assert law.integral.frozen == 0


@pytest.mark.parametrize('kind', ['pid', 'ctc'])
@pytest.mark.parametrize('antiwindup', ANTIWINDUP)
def test_time_going_backwards_raises(kind, antiwindup):
    """An update at an earlier time than the previous one raises ValueError."""
    law = make_law(kind, antiwindup)
    q, dq, ref = constant_error_reference()
    law.update(1.0, q, dq, ref)
    law.update(1.5, q, dq, ref)
    with pytest.raises(ValueError, match='time'):
        law.update(1.2, q, dq, ref)


def test_unknown_antiwindup_is_refused():
    """An antiwindup name that is not known raises ValueError naming it."""
    with pytest.raises(ValueError, match='clamp'):
        independent_joint.PID(KP, KD, [1.0, 1.0], 1.18, antiwindup='clamp')


def test_ctc_antiwindup_judges_the_torque_that_the_coupled_integral_moves():
    """
    Do not freeze a joint whose torque another joint's integral moves through D(q).

    With joint 1 saturated and e1 tiny, integrating lowers tau1 (e2 is large and negative), so
    joint 1 must not be frozen.
    """
    p = schema.defaults(declarations.CONTROLLER).replace({'type': 'ctc', 'torque_limit': 0.1})
    law = builders.build_law(p, builders.build_model(p))
    q, dq = np.zeros(2), np.zeros(2)
    ref = Sample(np.array([0.001, -0.5]), np.zeros(2), np.zeros(2))
    law.update(0.0, q, dq, ref)
    before = law.integral.value.copy()
    tau = law.update(0.01, q, dq, ref)
    assert abs(tau[0]) > 0.1                               # joint 1 saturated
    assert law.integral.value[0] != before[0]              # and still integrating
