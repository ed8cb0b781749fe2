"""
Identification on noise-free runs of the offline simulation (`support.identification_runs`).

The first series identifies, the second is held out.
"""

import numpy as np
import pytest

from arm_control.identify import base as bases
from arm_control.identify import estimate
from arm_control.sim.effects import Sensor
from support import identification_runs as recorded

ARMS = [('source_2dof', 1.0), ('planar_3dof', 0.8)]


@pytest.mark.parametrize('robot, amplitude', ARMS)
def test_noise_free_runs_give_the_base_parameters_and_the_held_out_torque(robot, amplitude):
    """
    Base parameters within 1e-6 of the truth, held-out torque within 1e-6 N m RMS.

    Measured: 1.5e-10 and 9.9e-8, 8.3e-9 and 7.8e-8 N m; with filtfilt's Butterworth on W
    and the torque (`derivatives.window`), 3.5e-8 and 5.5e-7, 1.6e-7 and 1.7e-7 N m. The
    efforts taken as torques half a step later (the cubic through four) gave 2.7e-6 and
    2.5e-6, 1.2e-6 N m (`derivatives.centred`).
    """
    model, theta, (fit, held_out) = recorded(robot, amplitude)
    base = bases.base_parameters(model)
    result = estimate.identify(model, [estimate.samples(model, *fit)], base)
    truth = base.of(theta)
    assert np.linalg.norm(result.beta - truth) <= 1e-6 * np.linalg.norm(truth)
    assert np.all(np.abs(result.beta - truth) <= 1e-6 * np.abs(truth).max())
    check = estimate.samples(model, *held_out)
    rms = check.rms(result.predict(check) - check.tau)
    assert np.all(rms < 1e-6), rms
    assert np.all(result.relative_std[np.abs(truth) > 1e-3] < 1e-3)


def test_a_run_without_effort_too_short_or_with_a_joint_held_is_refused():
    """Each refusal names what is missing: the effort, states, a cut-off, the parameters."""
    model, _, (fit, _) = recorded(*ARMS[0])
    t, q, effort = fit
    with pytest.raises(estimate.IdentifyError, match='no effort'):
        estimate.samples(model, t, q, np.full_like(effort, np.nan))
    with pytest.raises(estimate.IdentifyError, match='too short'):
        estimate.samples(model, t[:150], q[:150], effort[:150])
    step = np.where(t[:, None] < t[len(t) // 2], q[0], q[-1])     # power up to Nyquist's
    with pytest.raises(estimate.IdentifyError, match=r'times the positions\' bandwidth.*'
                                                     r'give --cutoff.*arm-control excite'):
        estimate.samples(model, t, step, effort)
    with pytest.raises(estimate.IdentifyError, match=r'cut-off 1e\+06 Hz .*\(bandwidth'):
        estimate.samples(model, t, q, effort, cutoff=1e6)
    still = q.copy()
    still[:, 1] = q[0, 1]       # joint2 never moves: its friction stays unknown
    base = bases.base_parameters(model)
    with pytest.raises(estimate.IdentifyError, match='cannot identify joint2.b; joint2.fc$'):
        estimate.identify(model, [estimate.samples(model, t, still, effort)], base)


@pytest.mark.parametrize('robot, amplitude', ARMS)
def test_with_sensor_noise_the_held_out_torque_is_within_1_2_of_the_true_parameters(
        robot, amplitude):
    """
    A 16-bit encoder and 1e-4 rad of noise on q, as the plant's sensor.* publish it.

    planar_3dof's light third joint needs the rows of the other joints kept while it is slow
    (a fit on the samples where no joint is slow had a fifth of them, and 3.5 times).
    """
    model, theta, runs = recorded(robot, amplitude)

    def measured(run, seed):
        t, q, effort = run
        sensor = Sensor(resolution=2 * np.pi / 2 ** 16, position_noise=1e-4, seed=seed)
        return t, np.array([sensor.measure(x, x)[0] for x in q]), effort

    base = bases.base_parameters(model)
    result = estimate.identify(model, [estimate.samples(model, *measured(runs[0], 1))], base)
    check = estimate.samples(model, *measured(runs[1], 2))
    floor = (base.columns(check.W) @ base.of(theta)).reshape(check.tau.shape) - check.tau
    assert np.all(check.rms(result.predict(check) - check.tau) <= 1.2 * check.rms(floor))


def test_the_information_weighs_each_joint_relative_to_its_own_torque():
    """
    A joint whose torque and regressor rows are 1000 times larger weighs as much as before.

    The consistent set is fitted through it (`consistent`): summed in N m, a light wrist's
    torque counted for nothing beside the shoulder's, and a prismatic joint's N were added to
    revolute joints' N m.
    """
    import dataclasses
    model, _, (fit, _) = recorded(*ARMS[0])
    base = bases.base_parameters(model)
    s = estimate.samples(model, *fit)
    scale = np.tile([1.0, 1000.0], len(s.t))[:, None]       # joint2's rows of W (N n, p)
    heavy = dataclasses.replace(s, W=s.W * scale, tau=s.tau * [1.0, 1000.0])
    a, b = (estimate.identify(model, [x], base).information for x in (s, heavy))
    assert np.allclose(a, b, rtol=1e-9, atol=1e-12 * np.abs(a).max())
