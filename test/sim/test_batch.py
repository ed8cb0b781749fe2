"""
Batched simulation: B scenarios in one vectorized loop give the numbers of B single runs.

Each scenario has its own arm (masses, lengths, inertias, friction, torque limit), gains,
initial state and reference; the batched run must equal the B single runs to 1e-12.
"""

import numpy as np
import pytest

from arm_control.sim import arm_plant, simulate
from arm_control.configure import builders, validation
from arm_control.control import computed_torque, independent_joint
from arm_control.studies import offline
from arm_control.params import declarations, schema
from arm_control.model.closed_form import ArmModel
from arm_control.reference.signals import Sine, Step
from arm_control.reference.trajectory import Trajectory

LAWS = ('pd', 'pid', 'pdg', 'ctc')
REFERENCES = ('step', 'sine')
FIELDS = simulate.SERIES
TOL = 1e-12
DURATION = 1.0


def random_batch(size, seed):
    """Arrays of `size` random scenarios: arm, gains, initial state and references."""
    rng = np.random.default_rng(seed)

    def u(low, high, *shape):
        return rng.uniform(low, high, (size,) + shape)
    # per joint poles (-a, -b) of e'' = u: K = [[a b, a + b]]; Ki < Kp Kd keeps the integrator
    # stable; the PD gains follow eq. 38 with Jp near the default arm's
    a, b = u(2, 6, 2), u(6, 12, 2)
    K = np.zeros((size, 2, 4))
    K[:, [0, 1], [0, 1]], K[:, [0, 1], [2, 3]] = a * b, a + b
    wn, zeta, Jp = u(8, 15, 2), u(0.7, 1.2, 2), u(0.02, 0.03, 2)
    return {
        'arm': dict(L=u(0.08, 0.12, 2), m=u(0.05, 0.5, 2), I=u(0.01, 0.03, 2),
                    b=u(0.1, 0.3, 2), fc=u(0.0, 0.05, 2), g=u(9.7, 9.9),
                    tau_max=u(0.8, 1.5)),
        'Kp': Jp * wn**2, 'Kd': 2 * zeta * wn * Jp, 'Ki': u(1.0, 5.0, 2),
        'K': K, 'Ki_ctc': u(0.1, 1.0, 2) * np.minimum(1.0, a * b * (a + b) / 2),
        'q0': u(-0.5, 0.5, 2), 'dq0': u(-1, 1, 2), 'target': u(-1.5, 1.5, 2),
        'sine': dict(amplitude=u(0.2, 1.2, 2), omega=u(0.5, 3.0, 2), phase=u(-1, 1, 2),
                     offset=u(-0.3, 0.3, 2)),
    }


def pick(tree, i):
    """Scenario i of a batch of arrays (row i of every array, recursively)."""
    return {k: pick(v, i) if isinstance(v, dict) else v[i] for k, v in tree.items()}


def build(kind, reference_kind, s):
    """Plant, law and reference of scenario arrays `s` (batched or single alike)."""
    model = ArmModel(**s['arm'])
    tau_max = s['arm']['tau_max']
    law = {
        'pd': lambda: independent_joint.PD(s['Kp'], s['Kd']),
        'pdg': lambda: independent_joint.PDG(s['Kp'], s['Kd'], model),
        'pid': lambda: independent_joint.PID(s['Kp'], s['Kd'], s['Ki'], tau_max),
        'ctc': lambda: computed_torque.CTC(model, s['K'], s['Ki_ctc'], tau_max),
    }[kind]()
    ref = Step(s['target']) if reference_kind == 'step' else Sine(**s['sine'])
    return arm_plant.Plant(model, s['q0'], s['dq0']), law, ref


def assert_runs_equal(batched, singles):
    """Every array of scenario i of `batched` equals that of singles[i] to TOL."""
    for i, single in enumerate(singles):
        for name in FIELDS:
            np.testing.assert_allclose(getattr(batched, name)[:, i], getattr(single, name),
                                       rtol=0, atol=TOL, err_msg=f'scenario {i}, {name}')


@pytest.mark.parametrize('reference_kind', REFERENCES)
@pytest.mark.parametrize('kind', LAWS)
def test_batch_of_one_equals_single_run(kind, reference_kind):
    """A batch of one scenario gives the single run's numbers, for every law."""
    s = pick(random_batch(1, seed=1), 0)
    one = {k: ({kk: np.asarray(vv)[np.newaxis] for kk, vv in v.items()} if isinstance(v, dict)
               else np.asarray(v)[np.newaxis]) for k, v in s.items()}
    single = simulate.simulate(*build(kind, reference_kind, s), DURATION)
    batched = simulate.simulate(*build(kind, reference_kind, one), DURATION)
    assert batched.q.shape == (single.q.shape[0], 1, 2)
    assert_runs_equal(batched, [single])


@pytest.mark.parametrize('reference_kind', REFERENCES)
@pytest.mark.parametrize('kind', LAWS)
def test_batch_of_different_scenarios_equals_single_runs(kind, reference_kind):
    """
    Run seven scenarios as one batch, equal to the seven single runs.

    Random gains, arms, limits, initial states, references; the steps saturate, so the clip and
    anti-windup act.
    """
    size = 7
    s = random_batch(size, seed=2)
    batched = simulate.simulate(*build(kind, reference_kind, s), DURATION)
    singles = [simulate.simulate(*build(kind, reference_kind, pick(s, i)), DURATION)
               for i in range(size)]
    assert_runs_equal(batched, singles)
    if reference_kind == 'step':
        at_limit = np.abs(batched.tau) >= s['arm']['tau_max'][:, None] * (1 - 1e-12)
        assert at_limit.any(), 'the test should drive some scenario into saturation'


def test_saturation_is_per_scenario():
    """Each scenario's torque is clipped to its own tau_max."""
    limits = np.array([0.5, 1.0, 2.0])
    model = ArmModel(tau_max=limits)
    plant = arm_plant.Plant(model, np.zeros((3, 2)))
    applied = plant.step(np.array([[5.0, -5.0], [0.7, -3.0], [1.5, 9.0]]), 1e-3)
    np.testing.assert_array_equal(applied, [[0.5, -0.5], [0.7, -1.0], [1.5, 2.0]])


def test_shared_law_and_reference_apply_to_every_scenario():
    """A single law and reference with a batched plant: each scenario as if run alone."""
    s = random_batch(4, seed=3)
    model = ArmModel(**s['arm'])
    law = computed_torque.CTC(ArmModel(), [[36.0, 0, 13, 0], [0, 36, 0, 13]], [0.6, 0.6], 1.18)
    ref = Sine(1.0, 1.0)
    batched = simulate.simulate(arm_plant.Plant(model, s['q0'], s['dq0']), law, ref, DURATION)
    singles = [simulate.simulate(arm_plant.Plant(m, s['q0'][i], s['dq0'][i]), law, ref,
                                 DURATION) for i, m in enumerate(model.unstack())]
    assert_runs_equal(batched, singles)


def test_shared_trajectory_reference():
    """A joint_trajectory_controller-style Trajectory serves a batch as one shared reference."""
    s = random_batch(3, seed=4)
    traj = Trajectory([0.5, 1.0], [[0.5, -0.5], [1.0, 0.2]])
    plant, law, _ = build('pid', 'step', s)
    batched = simulate.simulate(plant, law, traj, DURATION)
    singles = [simulate.simulate(*build('pid', 'step', pick(s, i))[:2], traj, DURATION)
               for i in range(3)]
    assert_runs_equal(batched, singles)


def test_batch_of_the_default_configuration():
    """Four copies of the table's defaults (CTC on sin t from q' = 1) equal `offline.run`."""
    plant_p, ctrl_p, ref_p = (
        validation.validate(s, schema.defaults(s).replace(changes)) for s, changes in (
            (declarations.PLANT, {'initial_velocity': [1.0, 1.0]}),
            (declarations.CONTROLLER, {'type': 'ctc'}),
            (declarations.REFERENCE, {'kind': 'sine'})))
    single = offline.run(plant_p, ctrl_p, ref_p, duration=DURATION)
    model = ArmModel.stack([builders.build_model(plant_p)] * 4)
    law = builders.build_law(ctrl_p, builders.build_model(ctrl_p))
    batched = simulate.simulate(arm_plant.Plant(model, dq0=(1.0, 1.0)), law,
                                offline.reference_of(ref_p), DURATION)
    assert_runs_equal(batched, [single] * 4)


def test_shapes():
    """Model terms, law outputs, reference samples and the Run have the batch's shapes."""
    size, n = 5, 40
    s = random_batch(size, seed=5)
    model = ArmModel(**s['arm'])
    q, dq = s['q0'], s['dq0']
    assert model.batch_shape == (size,) and ArmModel().batch_shape == ()
    assert model.m.shape == (size, 2) and model.tau_max.shape == (size,)
    for term in (model.G(q), model.F(dq), model.V(q, dq), model.Cdq(q, dq),
                 model.forward_dynamics(q, dq, dq), model.inverse_dynamics(q, dq, dq)):
        assert term.shape == (size, 2)
    assert model.D(q).shape == model.C(q, dq).shape == (size, 2, 2)
    assert model.kinetic_energy(q, dq).shape == model.potential_energy(q).shape == (size,)
    assert model.G(np.zeros((n, size, 2))).shape == (n, size, 2)
    for ref in (Step(s['target']), Sine(**s['sine'])):
        assert ref.batch_shape == (size,)
        assert all(x.shape == (size, 2) for x in ref.sample(0.3)[:3])
    for kind in LAWS:
        plant, law, ref = build(kind, 'sine', s)
        assert law.batch_shape == plant.batch_shape == (size,)
        assert law.update(0.0, q, dq, ref.sample(0.0)).shape == (size, 2)
    run = simulate.simulate(plant, law, ref, n * 1e-3)
    assert run.batch_shape == (size,)
    for name in FIELDS:
        assert getattr(run, name).shape == (n, size, 2)
    one = run.scenario(2)
    assert one.q.shape == (n, 2) and one.tau_max == s['arm']['tau_max'][2]
    np.testing.assert_array_equal(one.e, run.e[:, 2])


def test_batched_model_equals_each_single_model():
    """Every term of a batched model equals the single model's, also with a payload each."""
    s = random_batch(6, seed=6)
    singles = [ArmModel(**pick(s['arm'], i)) for i in range(6)]
    batched = ArmModel.stack(singles)
    assert batched == ArmModel(**s['arm'])
    assert batched.unstack() == singles
    rng = np.random.default_rng(7)
    q, dq, ddq = (rng.uniform(-2, 2, (6, 2)) for _ in range(3))
    payload = rng.uniform(0, 0.3, 6)
    loaded = batched.with_payload(payload)
    for i, single in enumerate(singles):
        for got, model in ((batched, single), (loaded, single.with_payload(payload[i]))):
            np.testing.assert_allclose(got.D(q)[i], model.D(q[i]), rtol=1e-15)
            np.testing.assert_allclose(got.V(q, dq)[i], model.V(q[i], dq[i]), rtol=1e-14)
            np.testing.assert_allclose(got.forward_dynamics(q, dq, ddq)[i],
                                       model.forward_dynamics(q[i], dq[i], ddq[i]), rtol=1e-13)
            np.testing.assert_allclose(got.inverse_dynamics(q, dq, ddq)[i],
                                       model.inverse_dynamics(q[i], dq[i], ddq[i]), rtol=1e-13)


def test_single_model_keeps_floats():
    """A single model's parameters stay tuples of floats, with_payload too."""
    model = ArmModel().with_payload(0.1)
    assert model.batch_shape == ()
    assert isinstance(model.m, tuple) and all(type(v) is float for v in model.m + model.lc)
    assert type(model.tau_max) is float and hash(model) == hash(ArmModel().with_payload(0.1))
    assert ArmModel().with_payload(0.0) == ArmModel()


def test_batched_urdf_is_refused():
    with pytest.raises(ValueError, match='batch'):
        ArmModel(m=np.ones((2, 2))).urdf()


@pytest.mark.parametrize('make', [
    lambda: ArmModel(m=np.ones((3, 2)), L=np.full((4, 2), 0.1)),
    lambda: ArmModel(m=np.ones((3, 2)), tau_max=np.ones(4)),
    lambda: ArmModel(m=np.ones((3, 3))),
    lambda: independent_joint.PD(np.ones((3, 2)), np.ones((4, 2))),
    lambda: independent_joint.PDG(np.ones((3, 2)), np.ones((3, 2)), ArmModel(m=np.ones((4, 2)))),
    lambda: independent_joint.PID(np.ones((3, 2)), np.ones((3, 2)), np.ones((4, 2)), 1.0),
    lambda: independent_joint.PID(np.ones((3, 2)), np.ones(2), np.ones(2), np.ones(4)),
    lambda: computed_torque.CTC(ArmModel(), np.ones((3, 2, 4)), np.ones((4, 2)), 1.0),
    lambda: computed_torque.CTC(ArmModel(m=np.ones((4, 2))), np.ones((3, 2, 4)), np.ones(2), 1.0),
    lambda: Sine(np.ones((3, 2)), np.ones((4, 2))),
    lambda: Step(np.ones((3, 2)), initial=np.ones((4, 2))),
    lambda: arm_plant.Plant(ArmModel(m=np.ones((4, 2))), np.zeros((3, 2))),
    lambda: arm_plant.Plant(ArmModel(), np.zeros((3, 2)), np.zeros((4, 2))),
], ids=['model', 'model-tau_max', 'model-joints', 'pd', 'pdg', 'pid', 'pid-tau_max', 'ctc',
        'ctc-model', 'sine', 'step', 'plant', 'plant-dq0'])
def test_inconsistent_batch_sizes_are_refused(make):
    """Parts of one object with different batch sizes raise ValueError on construction."""
    with pytest.raises(ValueError, match='batch|shape'):
        make()


@pytest.mark.parametrize('law, ref', [
    (independent_joint.PD(np.ones((4, 2)), np.ones((4, 2))), Sine(1.0, 1.0)),
    (independent_joint.PD(np.ones(2), np.ones(2)), Step(np.ones((4, 2)))),
], ids=['law', 'reference'])
@pytest.mark.parametrize('q0', [np.zeros((3, 2)), np.zeros(2)], ids=['batch', 'single'])
def test_simulate_refuses_parts_of_another_batch(law, ref, q0):
    """A law or reference batched for 4 scenarios cannot drive a plant of 3 (or of one)."""
    with pytest.raises(ValueError, match='batch sizes differ'):
        simulate.simulate(arm_plant.Plant(ArmModel(), q0), law, ref, 0.01)
