"""
The arms shipped with the package (robots).

Their figures against their sources, the physics of their models, and the n-joint laws and
designs on them (PD, PID, PD+G, CTC), joint limits.
"""

import functools

import numpy as np
import pytest
from scipy.optimize import fsolve

from arm_control.sim import arm_plant, effects, simulate
from arm_control.configure import builders
from arm_control.control import ctc_design, design, independent_joint
from arm_control.params import declarations, schema
from arm_control import robots
from arm_control.control.design import UnstableDesign
from arm_control.model.closed_form import ArmModel
from arm_control.reference.signals import Step
from arm_control.reference.trajectory import Trajectory

N_JOINT_ARMS = ('planar_3dof', 'ur5_like')


@functools.lru_cache(maxsize=None)
def arm(name):
    return robots.load(name)


def home(name):
    return np.array(robots.default_design(name, arm(name))['initial_position'])


def law(kind, name, model=None, **changes):
    """
    Build the law `kind` of the arm's default design as the controller node builds it.

    With `closed_form` as the controller's model of the arm (the arm itself by default).
    """
    p = schema.defaults(declarations.CONTROLLER).replace(
        {**robots.default_design(name, arm(name)), 'type': kind, **changes})
    return builders.build_law(p, arm(name) if model is None else model)


def random_poses(name, count, seed):
    """`count` random joint positions within the arm's limits (+-pi for a continuous joint)."""
    lower, upper = (np.clip(x, -np.pi, np.pi) for x in arm(name).position_limits)
    return np.random.default_rng(seed).uniform(lower, upper, (count, arm(name).n))


# --- the figures of the shipped arms ---------------------------------------------------------

UR5_DH = [(0.0, 0.089159, np.pi / 2), (-0.425, 0.0, 0.0), (-0.39225, 0.0, 0.0),
          (0.0, 0.10915, np.pi / 2), (0.0, 0.09465, -np.pi / 2), (0.0, 0.0823, 0.0)]
UR5_MASS = [3.7, 8.393, 2.33, 1.219, 1.219, 0.1879]   # UR's published figures, kg
UR5_COM = [(0.0, -0.02561, 0.00193), (0.2125, 0.0, 0.11336), (0.15, 0.0, 0.0265),
           (0.0, -0.0018, 0.01634), (0.0, 0.0018, 0.01634), (0.0, 0.0, -0.001159)]


def dh_frames(q):
    """Give the DH frames 1..6 of the UR5 at q, from UR's table (standard DH)."""
    T, frames = np.eye(4), []
    for theta, (a, d, alpha) in zip(q, UR5_DH):
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        T = T @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                          [0, sa, ca, d], [0, 0, 0, 1]])
        frames.append(T)
    return frames


def test_ur5_like_is_urs_kinematics_and_masses():
    """
    Place ur5_like's flange where UR's DH table puts it, with UR's masses and centres of mass.

    Each link's centre of mass is UR's published point in that link's DH frame.
    """
    import pinocchio as pin
    model = arm('ur5_like')
    pm, data = model._model, model._model.createData()
    for q in random_poses('ur5_like', 5, seed=1):
        pin.framesForwardKinematics(pm, data, q)
        frames = dh_frames(q)
        flange = data.oMf[pm.getFrameId('tool0')]
        np.testing.assert_allclose(flange.translation, frames[-1][:3, 3], atol=1e-12)
        np.testing.assert_allclose(flange.rotation, frames[-1][:3, :3], atol=1e-12)
        for i in range(6):
            body = pm.inertias[i + 1]
            com = data.oMi[i + 1].act(body.lever)
            np.testing.assert_allclose(com, frames[i][:3, :3] @ UR5_COM[i] + frames[i][:3, 3],
                                       atol=1e-6)
            assert body.mass == pytest.approx(UR5_MASS[i])
    np.testing.assert_array_equal(model.tau_max, [150, 150, 150, 28, 28, 28])


def test_source_arm_design_is_the_source_and_configs():
    """The default design of source_2dof is the source's and the table's defaults."""
    d, c = robots.default_design('source_2dof'), schema.defaults(declarations.CONTROLLER)
    for name in ('pd.zeta', 'pd.wn', 'pd.Jp', 'pid.ki', 'ctc.poles', 'ctc.ki'):
        assert d[name] == c.to_dict()[name], name
    assert d['torque_limit'] == [c.torque_limit] * 2


# --- physics of the n-joint models -----------------------------------------------------------

@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_inertia_matrix_symmetric_positive_definite(name):
    """D(q) is symmetric with positive eigenvalues at random poses."""
    for q in random_poses(name, 100, seed=2):
        D = arm(name).D(q)
        np.testing.assert_array_equal(D, D.T)
        assert np.all(np.linalg.eigvalsh(D) > 0)


@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_gravity_is_gradient_of_potential_energy(name):
    """G(q) equals the central finite-difference gradient of the potential energy."""
    model, h = arm(name), 1e-6
    for q in random_poses(name, 30, seed=3):
        grad = [(model.potential_energy(q + h * e) - model.potential_energy(q - h * e)) / (2 * h)
                for e in np.eye(model.n)]
        np.testing.assert_allclose(model.G(q), grad, rtol=1e-7, atol=1e-7)


def energy_drift(model, q0, dq0, dt, duration=10.0):
    """Give the largest |E(t) - E(0)| of the arm left to itself (zero torque), the plant at dt."""
    plant = arm_plant.Plant(model, q0, dq0)
    energy = [model.kinetic_energy(q0, dq0) + model.potential_energy(q0)]
    for _ in range(int(round(duration / dt))):
        plant.step(np.zeros(model.n), dt)
        energy.append(model.kinetic_energy(plant.q, plant.dq) + model.potential_energy(plant.q))
    return np.max(np.abs(np.array(energy) - energy[0])), energy[0]


@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_energy_conserved_without_friction(name):
    """
    Keep T + P within the RK4 error over 10 s at 1 kHz with no friction and zero torque.

    Below 1e-5 of E, and more than 4 times smaller at half the step (the drift is the
    integrator's, shrinking with its step, not the model's).
    """
    model = arm(name)
    free = model.with_friction(b=np.zeros(model.n), fc=np.zeros(model.n))
    q0, dq0 = home(name) + 0.3, np.ones(model.n)
    drift, E0 = energy_drift(free, q0, dq0, 1e-3)
    assert drift < 1e-5 * abs(E0)
    assert energy_drift(free, q0, dq0, 5e-4)[0] < drift / 4
    assert energy_drift(model, q0, dq0, 1e-3, 1.0)[0] > 1e3 * drift   # friction does show


# --- the n-joint laws and their designs ------------------------------------------------------

def test_eq_38_takes_jp_from_d_at_the_initial_position():
    """Jp defaults to the diagonal of D at home; eq. 38 then places each joint's poles."""
    model, q0 = arm('ur5_like'), home('ur5_like')
    d = robots.default_design('ur5_like')
    np.testing.assert_allclose(d['pd.Jp'], np.diagonal(model.D(q0)))
    Kp, Kd = design.pd_gains(d['pd.zeta'], d['pd.wn'], d['pd.Jp'])
    for poles, wn in zip(design.independent_joint_poles(Kp, Kd, d['pd.Jp']), d['pd.wn']):
        np.testing.assert_allclose(poles, [-wn, -wn], rtol=1e-6)


def test_ctc_state_feedback_is_per_joint_for_n_joints():
    """
    Give K = [a b I, (a + b) I] for each joint's pair of poles given n times.

    Each joint's own e_i'' = u_i, no coupling, as the source's K for two joints.
    """
    K = ctc_design.ctc_state_feedback(robots.default_design('ur5_like')['ctc.poles'])
    first, second = robots.DESIGNS['ur5_like']['ctc_poles']
    np.testing.assert_allclose(K, np.hstack([first * second * np.eye(6),
                                             -(first + second) * np.eye(6)]), atol=1e-9)


def test_unstable_n_joint_designs_are_refused():
    """
    Refuse a PID integral beyond the Routh bound or a negative CTC Ki, naming it.

    Naming that joint or the design.
    """
    ki = [1.0] * 6
    ki[5] = 1e3
    with pytest.raises(UnstableDesign, match='joint 6'):
        law('pid', 'ur5_like', **{'pid.ki': ki})
    ki = [1.0] * 6
    ki[2] = -0.5
    with pytest.raises(UnstableDesign, match='CTC with its integrator'):
        law('ctc', 'ur5_like', **{'ctc.ki': ki})
    for kind in declarations.TYPES:
        law(kind, 'ur5_like')    # the default design passes its checks


def quintic(q0, q1, move=2.0, hold=2.0):
    """Make a quintic JointTrajectory from rest at q0 to rest at q1, then holding q1."""
    n = len(q0)
    return Trajectory([0.0, move, move + hold], [q0, q1, q1], np.zeros((3, n)), np.zeros((3, n)))


@functools.lru_cache(maxsize=None)
def run(name, kind, mass=1.0, duration=4.0):
    """
    Run the arm's law `kind` on a quintic move of 0.5 rad on every joint from home.

    Its model's masses times `mass`, from rest at home.
    """
    q0 = home(name)
    model = arm(name) if mass == 1.0 else arm(name).with_mass_scale(mass)
    return simulate.simulate(arm_plant.Plant(arm(name), q0), law(kind, name, model),
                             quintic(q0, q0 + 0.5), duration)


@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_pdg_holds_a_pose_with_no_steady_state_error(name):
    """PD+G brings the arm from 0.2 rad away to a reachable pose and holds it exactly."""
    q0 = home(name)
    result = simulate.simulate(arm_plant.Plant(arm(name), q0 + 0.2), law('pdg', name), Step(q0),
                               5.0)
    assert np.max(np.abs(result.e[-1])) < 1e-9
    assert np.max(np.abs(result.dq[-1])) < 1e-9


@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_pd_steady_state_error_is_gravity_over_kp(name):
    """
    Stop PD where Kp e = G(q).

    The arm settles at the root of Kp (q_d - q) = G(q), solved here on its own, with
    e = Kp^-1 G(q) there.
    """
    q_d, pd = home(name), law('pd', name)
    result = simulate.simulate(arm_plant.Plant(arm(name), q_d), pd, Step(q_d), 8.0)
    rest = fsolve(lambda q: pd.Kp * (q_d - q) - arm(name).G(q), q_d, xtol=1e-12)
    np.testing.assert_allclose(result.q[-1], rest, atol=1e-8)
    np.testing.assert_allclose(result.e[-1], arm(name).G(rest) / pd.Kp, atol=1e-8)
    assert np.max(np.abs(result.e[-1])) > 1e-2     # gravity does pull the arm off


@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_ctc_tracks_a_quintic_trajectory(name):
    """
    Track a quintic move of 0.5 rad to 1e-3 rad by CTC with the exact model.

    Without saturating; PD+G on the same move errs far more.
    """
    ctc, pdg = run(name, 'ctc'), run(name, 'pdg')
    assert np.max(np.abs(ctc.e)) < 1e-3
    assert np.all(np.abs(ctc.tau) < arm(name).tau_max)
    assert np.max(np.abs(pdg.e)) > 20 * np.max(np.abs(ctc.e))


@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_ctc_stays_stable_with_ten_percent_mass_error(name):
    """
    Stay stable on the same move by CTC whose model has every mass 10 % high.

    Its error stays below 0.1 rad (0.042 rad on planar_3dof, 0.016 on ur5_like when measured)
    and its integrator takes it down during the hold (the last 0.5 s below half the largest).
    """
    result = run(name, 'ctc', mass=1.1, duration=6.0)
    assert np.all(np.isfinite(result.q))
    peak = np.max(np.abs(result.e))
    assert 1e-3 < peak < 0.1
    assert np.max(np.abs(result.e[result.t > 5.5])) < 0.5 * peak


@pytest.mark.parametrize('name', N_JOINT_ARMS)
def test_pid_removes_the_steady_state_error(name):
    """
    Take the arm to the end of the move by PID (eq. 39).

    The integral does what G does for PD+G.
    """
    result = run(name, 'pid', duration=8.0)
    assert np.max(np.abs(result.e[-1])) < 1e-3


def test_per_joint_torque_limits_clip_each_joint():
    """
    Clip each joint to its own limit in the plant.

    PID's anti-windup freezes exactly the joint whose torque passes its own limit.
    """
    model = arm('ur5_like')
    plant = arm_plant.Plant(model, home('ur5_like'))
    applied = plant.step(np.full(6, 100.0), 1e-3)
    np.testing.assert_array_equal(applied, [100, 100, 100, 28, 28, 28])
    limits = np.array([10.0, 10.0, 10.0, 1.0, 1.0, 1.0])
    pid = independent_joint.PID(np.full(6, 5.0), np.zeros(6), np.ones(6), limits)
    ref = Step(np.full(6, 1.0)).sample(0.0)
    pid.update(0.0, np.zeros(6), np.zeros(6), ref)
    pid.update(0.1, np.zeros(6), np.zeros(6), ref)   # |5 e| = 5: past the wrists' limit only
    np.testing.assert_allclose(pid.integral.value, [0.1, 0.1, 0.1, 0.0, 0.0, 0.0])


# --- joint limits ----------------------------------------------------------------------------

def test_joint_limits_stop_a_joint_and_report_it():
    """
    Stop a joint driven past its limit near it, and report it at its limit.

    Within its torque over the stop's stiffness; the others are not at a limit; without the
    stop it passes the limit; within the limits the stop changes nothing.
    """
    model, q0 = arm('planar_3dof'), np.array([0.5, 2.3, 0.0])
    limits = effects.JointLimits.for_model(model, q0)
    target = np.array([0.5, 3.5, 0.0])                # beyond joint 2's upper limit 2.5
    pdg = law('pdg', 'planar_3dof')
    stopped = arm_plant.Plant(model, q0, limits=limits)
    free = arm_plant.Plant(model, q0)
    reports = []
    for _ in range(2000):
        for plant in (stopped, free):
            plant.step(pdg.update(0.0, plant.q, plant.dq, Step(target).sample(0.0)), 1e-3)
        reports.append(stopped.at_limit.copy())
    upper = model.position_limits[1][1]
    assert free.q[1] > upper + 0.5
    # at rest against the stop, its spring takes what the torque and gravity leave: tau - G
    assert np.max(np.abs(stopped.dq)) < 1e-6
    np.testing.assert_allclose(stopped.q[1] - upper, (stopped.tau[1] - model.G(stopped.q)[1])
                               / limits.stiffness[1], rtol=1e-6)
    assert reports[-1].tolist() == [False, True, False] and not reports[0].any()
    within = [simulate.simulate(arm_plant.Plant(model, q0, limits=lim), law('ctc', 'planar_3dof'),
                                quintic(q0, q0 - 0.3), 2.0) for lim in (limits, None)]
    np.testing.assert_array_equal(within[0].q, within[1].q)


def test_joint_limits_hold_the_closed_form_too():
    """
    Stop the source's arm at limits given to it (it has none of its own).

    The array path of the plant with the closed form's forward dynamics.
    """
    model = ArmModel()
    limits = effects.JointLimits([-0.5, -0.5], [0.5, 0.5], stiffness=200.0, damping=2.0)
    plant = arm_plant.Plant(model, limits=limits)
    result = simulate.simulate(plant, independent_joint.PDG([3.7872, 3.3984], [0.6312, 0.5664],
                                                            model), Step([1.0, -1.0]), 5.0)
    past = plant.q - np.clip(plant.q, -0.5, 0.5)      # at rest: the stops hold tau - G
    np.testing.assert_allclose(past, (plant.tau - model.G(plant.q)) / 200.0, rtol=1e-6)
    assert np.all(np.abs(past) > 1e-3) and plant.at_limit.tolist() == [True, True]
    assert np.all(np.abs(result.q[-1]) < 0.51)


def test_a_stop_pushes_and_never_pulls():
    """
    Push a joint back past a limit by a spring and a damper, never pull.

    Moving back out faster than the spring pushes, the damper would pull: the stop gives
    nothing then.
    """
    stop = effects.JointLimits([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], stiffness=100.0,
                               damping=10.0)
    np.testing.assert_allclose(stop.torque(np.array([1.01, -1.02, 0.5]),
                                           np.array([0.5, -0.1, 3.0])),
                               [-100 * 0.01 - 10 * 0.5, 100 * 0.02 + 10 * 0.1, 0.0])
    np.testing.assert_array_equal(stop.torque(np.array([1.01, -1.02, 0.0]),
                                              np.array([-1.0, 1.0, 0.0])), 0.0)
    assert stop.at_limit(np.array([1.0, -0.99, -1.5])).tolist() == [True, False, True]


def test_joint_limits_need_a_range():
    """A joint whose limits leave it no range is refused, naming the limits."""
    with pytest.raises(ValueError, match='lower < upper'):
        effects.JointLimits([0.0, -1.0], [0.0, 1.0])


def test_inner_limits_keep_a_tenth_inside_and_leave_a_continuous_joint_free():
    """A tenth of each range inside its limits; no limits, no margin, and no NaN warning."""
    import warnings
    from types import SimpleNamespace
    model = SimpleNamespace(position_limits=(np.array([-1.0, -np.inf, 0.0]),
                                             np.array([1.0, np.inf, 2.0])))
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        lower, upper = robots.inner_limits(model)
    assert lower.tolist() == [-0.8, -np.inf, 0.2] and upper.tolist() == [0.8, np.inf, 1.8]


def test_the_generic_home_is_zero_inside_the_limits_else_their_middle_without_a_warning():
    """Continuous joints: home 0, where inf - inf gave a NaN and numpy's RuntimeWarning."""
    import warnings
    from types import SimpleNamespace
    inf = np.inf
    model = SimpleNamespace(n=4, position_limits=(np.array([-inf, 0.5, 0.5, -1.0]),
                                                  np.array([inf, 1.5, inf, 1.0])))
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        home = robots.generic_design(model)['home']
    assert home == (0.0, 1.0, 0.5, 0.0), home     # a one-sided range: its (margin-less) limit
