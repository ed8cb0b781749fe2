"""
The plant's non-ideal effects in the pure-Python core; no ROS here.

The DC motor drive (eqs. 33-34, 38, 40), the dead-zone, backlash, Coulomb friction with
stiction, the sensor, and their parameters.
"""

import functools
from dataclasses import replace

import numpy as np
import pytest

from arm_control.studies import analysis, offline, scenarios
from arm_control.sim import arm_plant, effects, rk4, simulate
from arm_control.configure import builders, validation
from arm_control.control import design
from arm_control.params import declarations, schema
from arm_control.model.closed_form import ArmModel
from arm_control.model.motor import Motor
from arm_control.reference.signals import Step

VOLTAGE = {'command_interface': 'voltage'}


@functools.lru_cache(maxsize=None)
def _defaults():
    return tuple(validation.validate(s, schema.defaults(s))
                 for s in (declarations.PLANT, declarations.CONTROLLER, declarations.REFERENCE))


def defaults():
    """Fresh copies of the plant, controller and reference parameters of the table's defaults."""
    return tuple(schema.Params({k: list(v) if isinstance(v, list) else v
                                for k, v in p.to_dict().items()})
                 for p in _defaults())


def default_pd_gains(p):
    """Kp, Kd of eq. 38 as build_law designs them from the controller parameters p."""
    Jp, B, K = builders.joint_design(p)
    return design.pd_gains(p.pd.zeta, p.pd.wn, Jp, B, K)


def random_states(n, seed, speed=3.0):
    """Draw n random (q, q') rows, shape (n, 2) each."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-speed, speed, (n, 2))


# ---------------------------------------------------------------------------------------------
# Everything off


def test_defaults_build_the_ideal_plant():
    """With the default parameters no effect is on and measure() is the state itself."""
    P, _, _ = defaults()
    plant = builders.build_plant(P)
    assert plant.motor is None and plant.deadzone is None
    assert plant.backlash is None and plant.sensor is None
    assert plant.model == builders.build_model(P)
    plant.step(np.array([0.3, -0.2]), 1e-3)
    q, dq = plant.measure()
    assert q is plant.q and dq is plant.dq


@pytest.mark.parametrize('model', [ArmModel(), ArmModel(fc=(0.1, 0.05), b=(0.1, 0.3))],
                         ids=['default', 'coulomb'])
def test_ideal_plant_step_is_rk4_of_the_clipped_torque(model):
    """Plant(model).step is bit for bit rk4_step under clip(u, +-tau_max), and returns that."""
    qs, dqs = random_states(40, seed=1)
    commands = np.random.default_rng(2).uniform(-3.0, 3.0, (40, 2))
    assert np.any(np.abs(commands) > model.tau_max) and np.any(np.abs(commands) < model.tau_max)
    for q, dq, u, dt in zip(qs, dqs, commands, np.geomspace(1e-4, 1e-2, 40)):
        plant = arm_plant.Plant(model, q0=q, dq0=dq)
        applied = plant.step(u, dt)
        clipped = np.clip(u, -model.tau_max, model.tau_max)
        want_q, want_dq = rk4.rk4_step(model, q, dq, clipped, dt)
        assert np.array_equal(applied, clipped) and np.array_equal(plant.tau, clipped)
        assert np.array_equal(plant.q, want_q) and np.array_equal(plant.dq, want_dq)


# ---------------------------------------------------------------------------------------------
# DC motor, eqs. 33-34


MOTOR = Motor(Jm=(2e-4, 1e-4), Bm=(3e-4, 2e-4), Km=(0.07, 0.05), Ra=(1.5, 2.5), r=(0.25, 0.1),
              v_max=10.0)    # a motor and gear of its own on each joint
ARM = ArmModel(L=(0.2, 0.15), m=(0.5, 0.3), I=(3e-3, 2e-3), b=(0.05, 0.08), fc=(0.04, 0.02))


def test_motor_arm_satisfies_eq_33():
    """
    Solve eq. 33 with the rigid motor plant's q'', written from the plain arm's D, C, F, G.

    (r^2 D + Jm) q'' + (Bm + Km^2/Ra) q' + r^2 (C q' + F + G) = (r Km / Ra) v.
    """
    m, r = MOTOR, MOTOR.r
    qs, dqs = random_states(50, seed=3)
    vs = np.random.default_rng(4).uniform(-m.v_max, m.v_max, (50, 2))
    for q, dq, v in zip(qs, dqs, vs):
        ddq = m.arm(ARM).forward_dynamics(q, dq, m.gain * v)
        lhs = ((np.diag(r**2) @ ARM.D(q) + np.diag(m.Jm)) @ ddq + (m.Bm + m.Km**2 / m.Ra) * dq
               + r**2 * (ARM.C(q, dq) @ dq + ARM.F(dq) + ARM.G(q)))
        rhs = r * m.Km / m.Ra * v
        scale = np.max(np.abs(rhs)) + np.max(np.abs(np.diag(r**2) @ ARM.D(q) @ ddq))
        np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-9 * scale)


def test_motor_plant_integrates_the_motor_arm():
    """
    Clip v to +-v_max in Plant(motor=) and integrate motor.arm under gain v.

    It reports the joint torque gain v - emf q' = Km i / r with i = (v - Km q' / r) / Ra.
    """
    m = MOTOR
    qs, dqs = random_states(20, seed=5)
    vs = np.random.default_rng(6).uniform(-2 * m.v_max, 2 * m.v_max, (20, 2))
    for q, dq, v in zip(qs, dqs, vs):
        plant = arm_plant.Plant(ARM, q0=q, dq0=dq, motor=m)
        applied = plant.step(v, 1e-3)
        clipped = np.clip(v, -m.v_max, m.v_max)
        want_q, want_dq = rk4.rk4_step(m.arm(ARM), q, dq, m.gain * clipped, 1e-3)
        assert np.array_equal(plant.q, want_q) and np.array_equal(plant.dq, want_dq)
        current = (clipped - m.Km * dq / m.r) / m.Ra
        np.testing.assert_allclose(applied, m.Km * current / m.r, rtol=1e-12, atol=1e-12)


def unit_motor(k):
    """Drive in torque with r = 1, Km = Ra = k, no rotor: v is tau up to the back-EMF k q'."""
    P, _, _ = defaults()
    return {**VOLTAGE, 'motor.r': [1.0, 1.0], 'motor.Km': [k, k], 'motor.Ra': [k, k],
            'motor.Jm': [0.0, 0.0], 'motor.Bm': [0.0, 0.0], 'motor.v_max': P.arm.tau_max}


def test_unit_motor_is_the_torque_plant_up_to_back_emf():
    """
    Match the torque-driven PD step with a motor of r = 1, Km = Ra, Jm = Bm = 0.

    And v_max = tau_max: to 1e-3 rad (the design takes the back-EMF into Kd; it differs only
    while v saturates), and 10 times smaller Km = Ra give a smaller difference.
    """
    P, C, R = defaults()
    torque = offline.run(P, C, R, duration=5.0)
    diffs = []
    for k in (1e-3, 1e-4):
        motor = unit_motor(k)
        run = offline.run(P.replace(motor), C.replace(motor), R, duration=5.0)
        diffs.append(np.max(np.abs(run.q - torque.q)))
    assert diffs[0] < 1e-3
    assert 0 < diffs[1] < diffs[0] / 2


def test_pd_design_on_the_motor_is_critically_damped():
    """
    Put each joint's two poles at -wn (zeta = 1) by eq. 38 on the motor's joint model.

    Eq. 34: Jm + r^2 Jp, Bm + Km^2/Ra + r^2 B, r Km/Ra.
    """
    _, C, _ = defaults()
    p = C.replace(VOLTAGE)
    m = builders.build_motor(p)
    Jp, B, K = builders.joint_design(p)
    np.testing.assert_allclose(Jp, m.Jm + m.r**2 * np.array(C.pd.Jp), rtol=1e-12)
    np.testing.assert_allclose(B, m.Bm + m.Km**2 / m.Ra + m.r**2 * C.pd.B, rtol=1e-12)
    np.testing.assert_allclose(K, m.r * m.Km / m.Ra, rtol=1e-12)
    Kp, Kd = default_pd_gains(p)
    wn = np.array(C.pd.wn)
    np.testing.assert_allclose((B + K * Kd) / Jp, 2 * wn, rtol=1e-12)
    np.testing.assert_allclose(K * Kp / Jp, wn**2, rtol=1e-12)
    for poles, w in zip(design.independent_joint_poles(Kp, Kd, Jp, B, K), wn):
        assert len(poles) == 2
        np.testing.assert_allclose(poles, -w, rtol=0, atol=1e-5 * w)


def test_pd_on_the_motor_settles_where_the_voltage_holds_gravity():
    """PD step on the voltage plant comes to rest with gain Kp e = G(q): v = Kp e holds gravity."""
    P, C, R = defaults()
    run = offline.run(P.replace(VOLTAGE), C.replace(VOLTAGE), R, duration=10.0)
    gain = builders.build_motor(P.replace(VOLTAGE)).gain
    Kp, _ = default_pd_gains(C.replace(VOLTAGE))
    np.testing.assert_allclose(run.dq[-1], 0.0, atol=1e-6)
    assert np.all(np.abs(run.e[-1]) > 1e-3)
    G = ArmModel().G(run.q[-1])
    np.testing.assert_allclose(gain * Kp * run.e[-1], G, rtol=1e-2)
    np.testing.assert_allclose(analysis.residual(run.e)[0], np.abs(G) / (gain * Kp), rtol=2e-2)


def test_pdg_on_the_motor_has_no_steady_state_error():
    """PD+G with G / gain (eq. 40 in volts) removes the steady-state error of the step."""
    P, C, R = defaults()
    run = offline.run(P.replace(VOLTAGE), C.replace({**VOLTAGE, 'type': 'pdg'}), R, duration=10.0)
    steady, _ = analysis.residual(run.e)
    assert np.all(steady < 1e-6)


# ---------------------------------------------------------------------------------------------
# Dead-zone


def test_dead_zone_function():
    """dead_zone is 0 for |u| <= width and u - width sign(u) beyond, per joint."""
    width = np.array([0.1, 0.3])
    u = np.random.default_rng(7).uniform(-1.0, 1.0, (200, 2))
    out = effects.dead_zone(u, width)
    inside = np.abs(u) <= width
    assert inside.any() and (~inside).any()
    np.testing.assert_array_equal(out[inside], 0.0)
    np.testing.assert_allclose(out, np.where(inside, 0.0, u - width * np.sign(u)),
                               rtol=0, atol=1e-15)
    np.testing.assert_array_equal(effects.dead_zone(np.array([0.1, -0.3]), width), 0.0)


@functools.lru_cache(maxsize=None)
def dead_zone_run(law, width=(0.1, 0.05)):
    """Run a step to the default target with the dead-zone `width` in the plant, 20 s."""
    P, C, R = defaults()
    return offline.run(P.replace({'deadzone': list(width)}), C.replace({'type': law}), R,
                       duration=20.0)


def test_dead_zone_leaves_pdg_an_error_of_width_over_kp():
    """
    Rest with Kp e = w sign(u) under PD+G and a dead-zone w.

    The dead-zone eats w of the command, so |e| = w / Kp per joint, of the sign of the gravity
    torque held.
    """
    _, C, _ = defaults()
    width = np.array([0.1, 0.05])
    run = dead_zone_run('pdg')
    Kp, _ = default_pd_gains(C)
    np.testing.assert_allclose(run.dq[-1], 0.0, atol=1e-6)
    steady, _ = analysis.residual(run.e)
    np.testing.assert_allclose(steady, width / Kp, rtol=0.1)
    G = ArmModel().G(run.q[-1])
    np.testing.assert_allclose(run.e[-1], width * np.sign(G) / Kp, rtol=0.1)


def test_dead_zone_error_removed_by_pid():
    """Supply the missing w by PID's integral: its error ends below a tenth of w / Kp."""
    _, C, _ = defaults()
    width = np.array([0.1, 0.05])
    Kp, _ = default_pd_gains(C)
    steady, _ = analysis.residual(dead_zone_run('pid').e)
    assert np.all(steady < 0.1 * width / Kp)


def test_plant_reports_the_dead_zoned_torque():
    """The plant's torque (joint_states' effort) is the command clipped, then dead-zoned."""
    P, _, _ = defaults()
    width = np.array([0.1, 0.05])
    run = dead_zone_run('pdg')
    want = effects.dead_zone(np.clip(run.tau_command, -P.arm.tau_max, P.arm.tau_max),
                             width)
    assert np.array_equal(run.tau, want)
    small = np.abs(run.tau_command) <= width
    assert small.any()
    np.testing.assert_array_equal(run.tau[small], 0.0)


# ---------------------------------------------------------------------------------------------
# Backlash


def test_backlash_torque_pushes_and_never_pulls():
    """
    Push through the gear only beyond the gap, never pull (Backlash.torque).

    Zero within +-gap/2, beyond it k (delta - gap/2 sign) + c delta' of delta's sign; damping
    that would reverse the sign gives zero, not a pull.
    """
    bl = effects.Backlash(gap=(0.04, 0.1), stiffness=50.0, damping=0.5)
    half = np.array([0.02, 0.05])
    rng = np.random.default_rng(8)
    delta, ddelta = rng.uniform(-0.2, 0.2, (500, 2)), rng.uniform(-5.0, 5.0, (500, 2))
    tau = bl.torque(delta, ddelta)
    inside = np.abs(delta) <= half
    np.testing.assert_array_equal(tau[inside], 0.0)
    assert np.all(tau * delta >= 0)                                 # never pulls
    contact = bl.stiffness * (delta - half * np.sign(delta)) + bl.damping * ddelta
    pushing = ~inside & (contact * delta > 0)
    assert pushing.any() and (~inside & ~pushing).any()
    np.testing.assert_allclose(tau[pushing], contact[pushing], rtol=1e-12)
    np.testing.assert_array_equal(tau[~inside & ~pushing], 0.0)
    # just beyond the half gap, separating fast: damping would pull, the contact lets go
    np.testing.assert_array_equal(bl.torque(np.array([0.021, -0.051]),
                                            np.array([-5.0, 5.0])), 0.0)
    assert np.all(bl.torque(np.array([0.03, -0.06]), np.array([0.0, 0.0])) *
                  np.array([1, -1]) > 0)


def test_backlash_makes_pdg_limit_cycle_upright():
    """
    Keep oscillating at UPRIGHT under PD+G with backlash, where gravity holds no gear closed.

    A limit cycle, while on the ideal plant it comes to rest.
    """
    P, C, R = defaults()
    c, r = C.replace({'type': 'pdg'}), R.replace({'step.target': scenarios.UPRIGHT})
    _, ideal = analysis.residual(offline.run(P, c, r, duration=10.0).e)
    _, gapped = analysis.residual(offline.run(
        P.replace({**scenarios.EFFECTS['backlash']}), c, r, duration=10.0).e)
    assert np.all(ideal < 1e-9)
    assert np.max(gapped) > 1e-4


@pytest.mark.parametrize('motor', [None, Motor()], ids=['effort', 'voltage'])
def test_stiff_backlash_without_gap_is_the_rigid_gear(motor):
    """
    Move the actuator side with the link when there is no gap and a stiff contact.

    The plant is then the rigid one with the actuator's inertia on D's diagonal (with a motor:
    the drive gain v, the rotor's J_m / r^2, friction and back-EMF on the actuator side, as
    motor.arm puts them).
    """
    _, C, _ = defaults()
    inertia, arm = 0.01, ArmModel()
    law = builders.build_law(C if motor is None else C.replace(VOLTAGE), arm)
    bl = effects.Backlash(gap=(0.0, 0.0), stiffness=1e4, damping=5.0, inertia=inertia)

    def run(plant):
        return simulate.simulate(plant, law, Step([1.0, 1.0]), 1.0)
    geared = run(arm_plant.Plant(arm, substeps=4, motor=motor, backlash=bl))
    rigid = run(arm_plant.Plant(replace(arm, Jr=(inertia, inertia)), motor=motor))
    without = run(arm_plant.Plant(arm, motor=motor))
    assert np.max(np.abs(geared.q - rigid.q)) < 1e-3
    assert np.max(np.abs(without.q - rigid.q)) > 1e-2       # the actuator's inertia shows


def backlash_loop(plant, law, target, duration, dt=1e-3):
    """Run simulate's loop, also returning the actuator side's angle after each step."""
    ref, law_q, motor_q = Step(target), [], []
    law.reset()
    for k in range(int(round(duration / dt))):
        t = k * dt
        plant.step(law.update(t, *plant.measure(), ref.sample(t)), dt)
        law_q.append(plant.q)
        motor_q.append(plant.motor_q)
    return np.array(law_q), np.array(motor_q)


@pytest.mark.parametrize('gap', [0.05, 0.2])
def test_backlash_keeps_the_actuator_within_the_gap(gap):
    """
    Keep the actuator side within gap/2 plus the contact's deflection of the link.

    At most x with k x^2 / 2 = tau_max (gap + x) (all the drive's work across the gap stored in
    the contact); at rest, holding gravity, it sits at sign(tau) (gap/2 + |tau| / k) with tau = G.
    """
    P, C, _ = defaults()
    plant = builders.build_plant(P.replace({'backlash.gap': [gap, gap]}))
    bl, tau_max = plant.backlash, P.arm.tau_max
    law = builders.build_law(C.replace({'type': 'pdg'}), builders.build_model(C))
    q, motor_q = backlash_loop(plant, law, [1.0, 1.0], 5.0)
    x = (tau_max + np.sqrt(tau_max**2 + 2 * bl.stiffness * tau_max * gap)) / bl.stiffness
    delta = motor_q - q
    assert np.max(np.abs(delta)) <= gap / 2 + x
    assert np.max(np.abs(delta)) > gap / 2                  # the gear did close
    # at rest the contact carries the link's gravity torque, which the actuator applies
    np.testing.assert_allclose(plant.dq, 0.0, atol=1e-6)
    np.testing.assert_allclose(plant.motor_dq, 0.0, atol=1e-6)
    np.testing.assert_allclose(plant.tau, ArmModel().G(plant.q), rtol=0, atol=1e-6)
    np.testing.assert_allclose(delta[-1], np.sign(plant.tau) * (
        gap / 2 + np.abs(plant.tau) / bl.stiffness), rtol=0, atol=1e-6)


# ---------------------------------------------------------------------------------------------
# Coulomb friction: stiction (Karnopp) and smooth


STICKY = ArmModel(g=0.0, b=(0.0, 0.0), fc=(0.05, 0.05), fs=(0.1, 0.1), coulomb='stiction')


def hold_torque(model, tau, duration=1.0, dt=1e-3):
    """Run the plant of `closed_form` from rest for `duration` s under the constant torque tau."""
    plant = arm_plant.Plant(model)
    for _ in range(int(round(duration / dt))):
        plant.step(np.array(tau), dt)
    return plant


@pytest.mark.parametrize('tau', [(0.08, -0.08), (0.099, 0.0), (-0.06, 0.095)])
def test_stiction_holds_below_breakaway(tau):
    """
    Hold the arm at rest under 'stiction' with a torque between fc and fs, without gravity.

    The 'sign' model with the same fc would move.
    """
    plant = hold_torque(STICKY, tau)
    assert np.max(np.abs(plant.q)) < 1e-9
    sliding = hold_torque(replace(STICKY, coulomb='sign'), tau)
    assert np.max(np.abs(sliding.q)) > 1e-2


def test_stiction_breaks_away_above_fs():
    """
    Break joint 1 free against fc with tau1 = 0.12 > fs while joint 2 stays held.

    q1 = (tau1 - fc1) t^2 / (2 d11) with g = b = 0 and q2 = 0 (no Coriolis at q2 = 0).
    """
    tau1 = 0.12
    plant = hold_torque(STICKY, (tau1, 0.0))
    d11 = STICKY.D(np.zeros(2))[0, 0]
    np.testing.assert_allclose(plant.q[0], (tau1 - STICKY.fc[0]) / (2 * d11), rtol=1e-9)
    np.testing.assert_allclose(plant.dq[0], (tau1 - STICKY.fc[0]) / d11, rtol=1e-9)
    assert abs(plant.q[1]) < 1e-12


def test_stiction_sliding_is_coulomb_sign():
    """Both joints faster than coulomb_band feel fc sign(q'): q'' as the 'sign' model's."""
    model = ArmModel(fc=(0.05, 0.08), fs=(0.1, 0.12), coulomb='stiction', coulomb_band=0.01)
    sign = replace(model, coulomb='sign')
    qs, dqs = random_states(100, seed=9)
    dqs = np.where(np.abs(dqs) < 0.02, 0.02 * np.sign(dqs) + 0.02 * (dqs == 0), dqs)
    taus = np.random.default_rng(10).uniform(-1.0, 1.0, (100, 2))
    for q, dq, tau in zip(qs, dqs, taus):
        np.testing.assert_allclose(model.forward_dynamics(q, dq, tau),
                                   sign.forward_dynamics(q, dq, tau), rtol=1e-10, atol=1e-10)
    # the batch path of the same states agrees with the single ones
    np.testing.assert_allclose(model.forward_dynamics(qs, dqs, taus),
                               sign.forward_dynamics(qs, dqs, taus), rtol=1e-10, atol=1e-10)


def test_smooth_coulomb_is_tanh():
    """'smooth' friction is b q' + fc tanh(q' / band), and forward_dynamics uses it."""
    model = ArmModel(fc=(0.05, 0.08), coulomb='smooth', coulomb_band=0.1)
    qs, dqs = random_states(50, seed=11, speed=0.3)
    b, fc = np.array(model.b), np.array(model.fc)
    np.testing.assert_allclose(model.F(dqs), b * dqs + fc * np.tanh(dqs / 0.1), rtol=1e-12)
    taus = np.random.default_rng(12).uniform(-1.0, 1.0, (50, 2))
    for q, dq, tau in zip(qs, dqs, taus):
        want = np.linalg.solve(model.D(q), tau - model.Cdq(q, dq) - model.F(dq) - model.G(q))
        np.testing.assert_allclose(model.forward_dynamics(q, dq, tau), want, rtol=1e-9,
                                   atol=1e-9)


# ---------------------------------------------------------------------------------------------
# Sensor


def test_sensor_quantizes_to_resolution():
    """With resolution res the reported q are multiples of res within res/2 of q; q' exact."""
    res = 1e-3
    sensor = effects.Sensor(resolution=res)
    q, dq = random_states(200, seed=13)
    mq, mdq = sensor.measure(q, dq)
    np.testing.assert_allclose(mq, np.round(mq / res) * res, rtol=0, atol=1e-12)
    assert np.all(np.abs(mq - q) <= res / 2 + 1e-12)
    assert np.array_equal(mdq, dq)


def noise_sequence(sensor, n=500):
    q, dq = np.zeros(2), np.zeros(2)
    return np.array([np.concatenate(sensor.measure(q, dq)) for _ in range(n)])


def test_sensor_noise_is_seeded():
    """
    Draw the same noise from the same seed, and other noise from another.

    reset() starts the sequence again; the noise has the standard deviations asked for.
    """
    kwargs = dict(position_noise=0.01, velocity_noise=0.2)
    a = effects.Sensor(**kwargs, seed=3)
    first = noise_sequence(a)
    assert np.array_equal(first, noise_sequence(effects.Sensor(**kwargs, seed=3)))
    assert not np.allclose(first, noise_sequence(effects.Sensor(**kwargs, seed=4)))
    assert not np.allclose(first, noise_sequence(a))        # it goes on without reset
    a.reset()
    assert np.array_equal(first, noise_sequence(a))
    np.testing.assert_allclose(np.std(first, axis=0), [0.01, 0.01, 0.2, 0.2], rtol=0.15)
    np.testing.assert_allclose(np.mean(first, axis=0), 0.0, atol=0.03)


def test_sensor_changes_what_the_law_sees_not_the_arm():
    """
    Leave the state alone in measure(): a noisy run replays bit for bit without the sensor.

    A noisy sensor changes a PD run (the law sees the noise), but replaying that run's commands
    on a plant without sensor gives its recorded q bit for bit.
    """
    P, C, R = defaults()
    law = builders.build_law(C, builders.build_model(C))
    noisy_p = P.replace({'sensor.position_noise': 0.01, 'sensor.seed': 5})
    noisy = simulate.simulate(builders.build_plant(noisy_p), law, Step(R.step.target), 1.0)
    clean = simulate.simulate(builders.build_plant(P), law, Step(R.step.target), 1.0)
    assert np.max(np.abs(noisy.tau_command - clean.tau_command)) > 1e-3
    assert np.max(np.abs(noisy.q - clean.q)) > 0
    with_sensor, without = builders.build_plant(noisy_p), builders.build_plant(P)
    assert with_sensor.sensor is not None
    for k, u in enumerate(noisy.tau_command):
        assert np.array_equal(with_sensor.q, noisy.q[k]) and np.array_equal(without.q,
                                                                            noisy.q[k])
        with_sensor.measure()
        with_sensor.step(u, 1e-3)
        without.step(u, 1e-3)
    assert np.array_equal(with_sensor.q, without.q)
    assert np.array_equal(with_sensor.dq, without.dq)


# ---------------------------------------------------------------------------------------------
# Parameters


@pytest.mark.parametrize('override', [
    {'deadzone': [-1.0, 0.0]},
    {'backlash.gap': [0.0, -0.01]},
    {'backlash.stiffness': 0.0},
    {'sensor.resolution': -1e-3},
    {'arm.coulomb': 'viscous'},
    {'arm.fs': [-0.1, 0.0]},
    {'command_interface': 'current'},
], ids=lambda o: next(iter(o)))
def test_validate_refuses_bad_effect_parameters(override):
    """A negative width, gap, resolution or fs, an unknown Coulomb model or interface raise."""
    P, _, _ = defaults()
    with pytest.raises(schema.ConfigError, match=next(iter(override)).replace('.', r'\.')):
        validation.validate(declarations.PLANT, P.replace(override))


def test_controller_refuses_unknown_coulomb():
    """arm.coulomb is checked in the controller's parameters too."""
    _, C, _ = defaults()
    with pytest.raises(schema.ConfigError, match='arm.coulomb'):
        validation.validate(declarations.CONTROLLER, C.replace({'arm.coulomb': 'tanh'}))


def test_command_limit_follows_the_interface():
    """command_limit is torque_limit for effort commands and motor.v_max for voltage."""
    _, C, _ = defaults()
    c = C.replace({'torque_limit': 0.9, 'motor.v_max': 6.5})
    assert builders.command_limit(c) == 0.9
    assert builders.command_limit(c.replace(VOLTAGE)) == 6.5


def test_build_plant_turns_on_each_effect_given():
    """Each effect parameter set gives the plant that effect with its values, and no other."""
    P, _, _ = defaults()
    plant = builders.build_plant(P.replace({'deadzone': [0.1, 0.0]}))
    np.testing.assert_array_equal(plant.deadzone, [0.1, 0.0])
    assert plant.backlash is None and plant.sensor is None and plant.motor is None
    plant = builders.build_plant(P.replace({'backlash.gap': [0.0, 0.02],
                                            'backlash.stiffness': 50.0}))
    assert plant.backlash == effects.Backlash((0.0, 0.02), 50.0, P.backlash.damping,
                                              P.backlash.inertia)
    assert plant.deadzone is None and plant.sensor is None
    plant = builders.build_plant(P.replace({'sensor.velocity_noise': 0.1, 'sensor.seed': 7}))
    assert (plant.sensor.velocity_noise, plant.sensor.seed) == (0.1, 7)
    assert plant.backlash is None and plant.deadzone is None
    plant = builders.build_plant(P.replace({**VOLTAGE, 'motor.r': [0.5, 0.4]}))
    assert plant.motor == Motor(P.motor.Jm, P.motor.Bm, P.motor.Km, P.motor.Ra,
                                [0.5, 0.4], P.motor.v_max)
    assert plant.limit == P.motor.v_max
    plant = builders.build_plant(P.replace({'arm.coulomb': 'stiction', 'arm.fs': [0.2, 0.1]}))
    assert plant.model.coulomb == 'stiction' and plant.model.fs == (0.2, 0.1)
