import functools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from arm_control.studies import analysis, offline, scenarios
from arm_control.sim import arm_plant, simulate
from arm_control.control import independent_joint
from arm_control.params import declarations, schema
from arm_control.configure import validation
from arm_control.model.closed_form import ArmModel
from arm_control.reference.signals import Sine, Step

SCENARIOS = {s.name: s for s in scenarios.SECTION_7}
TAU_MAX = 1.18


def default_parameters():
    """Give the plant, controller and reference parameters of the table's defaults."""
    return tuple(validation.validate(s, schema.defaults(s))
                 for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE))


@functools.lru_cache(maxsize=None)
def section_7_run(name, initial_velocity=None, duration=None):
    """Run the source's section 7 scenario `name` with the table's defaults."""
    s = SCENARIOS[name]
    plant_p, controller_p, reference_p = scenarios.parameters(s, *default_parameters())
    if initial_velocity is not None:
        plant_p = plant_p.replace({'initial_velocity': list(initial_velocity)})
    return offline.run(plant_p, controller_p, reference_p, duration=duration or s.duration)


def section_7_metrics(name, **kwargs):
    """Metrics of a section 7 scenario over the scenario's window."""
    return analysis.metrics(section_7_run(name, **kwargs), SCENARIOS[name].metrics_from)


def test_section_7_scenarios_are_the_source_runs():
    """SECTION_7 has the source's four runs: PD and PD+G steps, PD+G and CTC on sin t."""
    assert [(s.controller, s.reference) for s in scenarios.SECTION_7] == [
        ('pd', 'step'), ('pdg', 'step'), ('pdg', 'sine'), ('ctc', 'sine')]
    p = default_parameters()
    assert p[2].step.target == [1.0, 1.0]
    assert p[2].sine.amplitude == [1.0, 1.0] and p[2].sine.omega == [1.0, 1.0]


def test_pd_step_small_steady_state_error():
    """PD on a 1 rad step settles with a small nonzero error (gravity), Figure 6."""
    m = section_7_metrics('pd_step')
    for j in range(2):
        assert 1e-3 < m['steady_state_error'][j] < 0.1


def test_pd_step_steady_state_error_balances_gravity():
    """At PD's rest point Kp e = G(q): the steady-state error is gravity over stiffness."""
    run = section_7_run('pd_step')
    Kp = np.array([3.7872, 3.3984])
    np.testing.assert_allclose(run.dq[-1], 0, atol=1e-4)
    np.testing.assert_allclose(Kp * run.e[-1], ArmModel().G(run.q[-1]), rtol=1e-3)


def test_pd_step_saturates_briefly():
    """Under PD the torques reach the limit, for less than a tenth of the 10 s run, Figure 7."""
    m = section_7_metrics('pd_step')
    for j in range(2):
        assert 0 < m['saturation_fraction'][j] < 0.1
    run = section_7_run('pd_step')
    assert np.max(np.abs(run.tau)) <= TAU_MAX
    assert np.max(np.abs(run.tau_command)) > TAU_MAX


def test_pdg_step_no_steady_state_error():
    """PD + gravity compensation removes the steady-state error of the step, Figure 8."""
    m = section_7_metrics('pdg_step')
    assert max(m['steady_state_error']) < 1e-6


def test_pdg_sine_error_about_five_hundredths():
    """PD+G on q_d = sin t keeps max |e| after 2 s near the source's 0.05 rad, Figure 10."""
    m = section_7_metrics('pdg_sine')
    # the source reads "about 0.05 rad" off its figure; here ~0.067 (joint 1), ~0.049 (joint 2)
    assert 0.03 < max(m['max_abs_error']) < 0.08
    assert all(0.03 < v < 0.08 for v in m['max_abs_error'])


def test_ctc_sine_error_at_most_a_hundredth():
    """CTC on q_d = sin t started on the reference keeps max |e| <= 0.01 rad, Figure 11."""
    m = section_7_metrics('ctc_sine')
    assert max(m['max_abs_error']) <= 0.01
    run = section_7_run('ctc_sine')
    np.testing.assert_allclose(run.q[0], 0.0)
    np.testing.assert_allclose(run.dq[0], [1.0, 1.0])


@pytest.mark.parametrize('pdg_start', [None, (1.0, 1.0)], ids=['pdg_from_rest', 'pdg_on_ref'])
def test_ctc_tracks_sine_much_better_than_pdg(pdg_start):
    """Under CTC max |e| after 2 s is at least 5 times smaller than PD+G's, from rest or on ref."""
    ctc = max(section_7_metrics('ctc_sine')['max_abs_error'])
    pdg = max(section_7_metrics('pdg_sine', initial_velocity=pdg_start)['max_abs_error'])
    assert 5 * ctc <= pdg


@pytest.mark.slow
def test_ctc_stays_bounded_over_two_minutes():
    """CTC on sin t stays finite with max |e| <= 0.01 rad over a 120 s run at 1 kHz."""
    run = section_7_run('ctc_sine', duration=120.0)
    assert len(run.t) == 120000
    for a in (run.q, run.dq, run.tau_command, run.tau):
        assert np.all(np.isfinite(a))
    assert np.max(np.abs(run.e[run.t >= 2.0])) <= 0.01
    # the error does not grow: the last 30 s (about 5 periods of sin t) are no worse than the
    # first 30 after 2 s
    late, early = run.e[run.t >= 90.0], run.e[(run.t >= 2.0) & (run.t < 32.0)]
    assert np.max(np.abs(late)) <= 1.5 * np.max(np.abs(early)) + 1e-6


# ---------------------------------------------------------------------------------------------
# Plant


def exact_step(model, q, dq, tau, dt):
    """Integrate dt under a constant torque by a tight adaptive integrator: the exact state."""
    def f(_, x):
        return np.concatenate([x[2:], model.forward_dynamics(x[:2], x[2:], tau)])
    x = solve_ivp(f, (0, dt), np.concatenate([q, dq]), method='DOP853', rtol=1e-12,
                  atol=1e-13).y[:, -1]
    return x[:2], x[2:]


@pytest.mark.parametrize('command', [(5.0, -5.0), (1.5, 0.3), (-0.2, 40.0)])
def test_plant_saturates_and_holds_torque(command):
    """Plant.step applies clip(command, +-tau_max), held constant over the step."""
    model = ArmModel()
    plant = arm_plant.Plant(model, q0=(0.3, -0.2), dq0=(0.5, 1.0))
    applied = plant.step(np.array(command), 1e-3)
    want = np.clip(command, -TAU_MAX, TAU_MAX)
    np.testing.assert_array_equal(applied, want)
    np.testing.assert_array_equal(plant.tau, want)
    # the state is that of the arm under the clipped torque held over the whole step
    q, dq = exact_step(model, np.array([0.3, -0.2]), np.array([0.5, 1.0]), want, 1e-3)
    np.testing.assert_allclose(plant.q, q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(plant.dq, dq, rtol=0, atol=1e-8)
    q_unclipped, _ = exact_step(model, np.array([0.3, -0.2]), np.array([0.5, 1.0]),
                                np.array(command), 1e-3)
    if not np.array_equal(want, command):
        assert np.max(np.abs(q_unclipped - plant.q)) > 1e-7


def test_plant_reset_restores_initial_state():
    """reset() puts the arm back to q0, q0' and zero torque."""
    plant = arm_plant.Plant(ArmModel(), q0=(0.3, -0.2), dq0=(0.5, 1.0))
    plant.step(np.array([1.0, 1.0]), 0.1)
    plant.reset()
    np.testing.assert_array_equal(plant.q, [0.3, -0.2])
    np.testing.assert_array_equal(plant.dq, [0.5, 1.0])
    np.testing.assert_array_equal(plant.tau, [0.0, 0.0])


@pytest.mark.parametrize('substeps', [0, -1])
def test_plant_refuses_no_substeps(substeps):
    """Plant(substeps < 1) raises ValueError naming substeps."""
    with pytest.raises(ValueError, match='substeps'):
        arm_plant.Plant(ArmModel(), substeps=substeps)


def pd_step_run(plant, rate=100.0, duration=1.0):
    """Run a PD step on `plant`, by default at a coarse rate."""
    law = independent_joint.PD([3.7872, 3.3984], [0.6312, 0.5664])
    return simulate.simulate(plant, law, Step([1.0, 1.0]), duration, rate)


def test_substeps_converge_at_fourth_order():
    """Plant(substeps=k) approaches the fine solution as k^-4; substeps = 1 is already close."""
    fine = pd_step_run(arm_plant.Plant(ArmModel(), substeps=64))
    errors = [np.max(np.abs(pd_step_run(arm_plant.Plant(ArmModel(), substeps=k)).q - fine.q))
              for k in (1, 2, 4)]
    assert errors[0] < 1e-5
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] / errors[1] > 8 and errors[1] / errors[2] > 8


@pytest.mark.parametrize('duration, rate', [(1.0, 1000.0), (0.2505, 200.0), (2.0, 250.0),
                                            (0.3333, 300.0)])
def test_run_has_one_row_per_control_step(duration, rate):
    """A run has round(duration * rate) rows at t = k / rate, starting from the plant's state."""
    plant = arm_plant.Plant(ArmModel(), q0=(0.1, 0.2), dq0=(-0.3, 0.4))
    run = pd_step_run(plant, rate, duration)
    n = round(duration * rate)
    for a in (run.q, run.dq, run.q_d, run.dq_d, run.tau_command, run.tau):
        assert a.shape == (n, 2)
    np.testing.assert_allclose(run.t, np.arange(n) / rate, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(run.q[0], [0.1, 0.2])
    np.testing.assert_array_equal(run.dq[0], [-0.3, 0.4])
    np.testing.assert_array_equal(run.tau, np.clip(run.tau_command, -TAU_MAX, TAU_MAX))
    np.testing.assert_array_equal(run.e, run.q_d - run.q)


def test_simulate_resets_the_law():
    """Two runs from the same start with the same PID law are identical (the law is reset)."""
    law = independent_joint.PID([3.7872, 3.3984], [0.6312, 0.5664], [4.0, 4.0], TAU_MAX)
    runs = []
    for _ in range(2):
        plant = arm_plant.Plant(ArmModel())
        runs.append(simulate.simulate(plant, law, Step([1.0, 1.0]), 0.5, 1000.0))
    np.testing.assert_array_equal(runs[0].q, runs[1].q)
    np.testing.assert_array_equal(runs[0].tau_command, runs[1].tau_command)


class OneAtATime:
    """
    A reference that samples one time at a time.

    The simulation takes its samples as it goes, where it samples a Step or a Sine at every time
    at once.

    """

    def __init__(self, reference):
        self.reference, self.batch_shape = reference, reference.batch_shape

    def sample(self, t):
        assert isinstance(t, float)
        return self.reference.sample(t)


@pytest.mark.parametrize('law, reference, q0', [
    (independent_joint.PDG([3.7872, 3.3984], [0.6312, 0.5664], ArmModel()), Sine([1.0, 1.0], 1.0),
     (0.0, 0.0)),
    (independent_joint.PID([3.7872, 3.3984], [0.6312, 0.5664], [4.0, 4.0], TAU_MAX),
     Step([1.0, 1.0], t0=0.3, initial=[0.2, -0.1]), (0.0, 0.0)),
    (independent_joint.PD(np.array([[3.0, 3.0], [5.0, 2.0]]), [0.6, 0.5]),
     Sine([[0.5, 1.0], [1.0, 0.2]], [1.0, 3.0], phase=0.3, offset=0.1), np.zeros((2, 2))),
    (independent_joint.PD([3.0, 3.0], [0.6, 0.5]), Step([1.0, 0.5]), np.zeros((3, 2))),
])
def test_a_reference_sampled_at_once_gives_the_run_sampled_one_time_at_a_time(law, reference,
                                                                              q0):
    """
    Sample Step and Sine at every time before the loop: the same run as sampling step by step.

    Bit for bit: single runs, a batched sine, a step shared by a batch.

    """
    runs = [simulate.simulate(arm_plant.Plant(ArmModel(), q0), law, r, 1.5, 1000.0)
            for r in (reference, OneAtATime(reference))]
    for name in simulate.SERIES:
        np.testing.assert_array_equal(getattr(runs[0], name), getattr(runs[1], name))
        assert getattr(runs[0], name).shape == (1500,) + np.shape(q0)


@pytest.mark.parametrize('duration, rate', [(0.0, 1000.0), (-1.0, 1000.0), (1.0, 0.0),
                                            (1.0, -5.0)])
def test_simulate_refuses_non_positive_duration_or_rate(duration, rate):
    """Refuse duration <= 0 or rate <= 0 in simulate (ValueError)."""
    with pytest.raises(ValueError, match='rate|duration'):
        simulate.simulate(arm_plant.Plant(ArmModel()), independent_joint.PD([1, 1], [1, 1]),
                          Step([0.0, 0.0]), duration, rate)


def test_simulate_refuses_run_without_samples():
    """A duration shorter than half a control period gives no samples: refused."""
    with pytest.raises(ValueError, match='duration'):
        simulate.simulate(arm_plant.Plant(ArmModel()), independent_joint.PD([1, 1], [1, 1]),
                          Step([0.0, 0.0]), 1e-4, 1000.0)


# ---------------------------------------------------------------------------------------------
# analysis.metrics on synthetic runs


def synthetic_run(t, q, q_d, tau=None, tau_max=TAU_MAX):
    """Build a Run of given positions and references (velocities unused by the metrics)."""
    q, q_d = np.asarray(q, float), np.asarray(q_d, float)
    tau = np.zeros_like(q) if tau is None else np.asarray(tau, float)
    return simulate.Run(t=t, q=q, dq=np.zeros_like(q), q_d=q_d, dq_d=np.zeros_like(q),
                        tau_command=tau, tau=tau, tau_max=tau_max)


RATE = 1000.0
T = np.arange(int(10 * RATE)) / RATE


@pytest.mark.parametrize('tc', [0.3, 0.5, 1.7])
def test_settling_time_of_first_order_step(tc):
    """For e = exp(-t / T) the 2% settling time is T ln 50, within one sample."""
    q_d = np.column_stack([np.ones_like(T), np.full_like(T, -1.5)])
    q0 = np.array([0.0, 0.5])
    q = q_d - (q_d - q0) * np.exp(-T / tc)[:, None]
    m = analysis.metrics(synthetic_run(T, q, q_d))
    for j in range(2):
        assert abs(m['settling_time'][j] - tc * np.log(50)) <= 1 / RATE
        assert m['overshoot'][j] == pytest.approx(0.0, abs=1e-12)


def test_settling_time_none_when_never_settled():
    """A step that is still outside the 2% band at the end has no settling time."""
    q_d = np.ones((len(T), 2))
    q = 1 - np.exp(-T / 5.0)[:, None] * np.ones(2)     # 13.5% error left at 10 s
    assert analysis.metrics(synthetic_run(T, q, q_d))['settling_time'] == [None, None]


@pytest.mark.parametrize('zeta', [0.2, 0.5, 0.7])
def test_overshoot_of_second_order_step(zeta):
    """An underdamped second-order step overshoots by exp(-pi zeta / sqrt(1 - zeta^2)) * 100%."""
    wn = 4.0
    wd = wn * np.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * T) * (np.cos(wd * T) + zeta / np.sqrt(1 - zeta**2)
                                      * np.sin(wd * T))
    # joint 1: 0 -> 1; joint 2: 0.5 -> -1.5, the same shape scaled by the step of -2
    q = np.column_stack([y, 0.5 - 2 * y])
    q_d = np.column_stack([np.ones_like(T), np.full_like(T, -1.5)])
    m = analysis.metrics(synthetic_run(T, q, q_d))
    want = 100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2))
    for j in range(2):
        assert m['overshoot'][j] == pytest.approx(want, abs=1e-3)


def test_saturation_fraction_and_max_torque():
    """saturation_fraction is the share of samples at +-tau_max; max_abs_torque the peak."""
    tau = np.full((len(T), 2), 0.5)
    tau[:2500, 0] = TAU_MAX
    tau[2500:3500, 0] = -TAU_MAX
    tau[100, 1] = -1.0
    q_d = np.ones((len(T), 2))
    m = analysis.metrics(synthetic_run(T, q_d, q_d, tau))
    assert m['saturation_fraction'] == pytest.approx([0.35, 0.0], abs=1e-12)
    assert m['max_abs_torque'] == pytest.approx([TAU_MAX, 1.0], abs=1e-15)


def test_error_metrics_of_constant_offset():
    """A constant error c gives max |e| = RMS e = steady-state |e| = |c|."""
    q_d = np.column_stack([np.ones_like(T), np.zeros_like(T)])
    q = q_d - np.array([0.01, -0.02])
    m = analysis.metrics(synthetic_run(T, q, q_d))
    for key in ('max_abs_error', 'rms_error', 'steady_state_error'):
        assert m[key] == pytest.approx([0.01, 0.02], rel=1e-9)


def test_metrics_window_starts_at_start():
    """metrics(run, start) ignores the samples before start."""
    q_d = np.zeros((len(T), 2))
    q = np.where((T < 2.0)[:, None], 0.5, 0.001) * np.ones(2)
    m = analysis.metrics(synthetic_run(T, q, q_d), start=2.0)
    assert m['max_abs_error'] == pytest.approx([0.001, 0.001], rel=1e-12)
    with pytest.raises(ValueError, match='no samples'):
        analysis.metrics(synthetic_run(T, q, q_d), start=20.0)


def test_settling_and_overshoot_none_on_a_sine():
    """On a sine reference settling time and overshoot do not apply: None."""
    ref = Sine([1.0, 1.0], [1.0, 1.0])
    q_d = np.array([ref.sample(t).q for t in T])
    m = analysis.metrics(synthetic_run(T, 0.9 * q_d, q_d))
    assert m['settling_time'] == [None, None]
    assert m['overshoot'] == [None, None]
    assert m['max_abs_error'] == pytest.approx([0.1, 0.1], rel=1e-6)


def test_last_keeps_the_last_seconds_of_every_series():
    """Run.last(s): the rows with t >= t_end - s, of t and of each series alike."""
    law = independent_joint.PD([3.0, 3.0], [0.5, 0.5])
    run = simulate.simulate(arm_plant.Plant(ArmModel()), law, Step([0.3, 0.1]), 1.0, 1000.0)
    tail = run.last(0.25)
    assert tail.t[0] == run.t[-251] and len(tail.t) == 251 and tail.tau_max == run.tau_max
    for name in simulate.SERIES:
        np.testing.assert_array_equal(getattr(tail, name), getattr(run, name)[-251:])
