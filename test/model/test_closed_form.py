import xml.etree.ElementTree as ET

import numpy as np
import pytest

from arm_control.model.closed_form import ArmModel
from arm_control.sim.rk4 import rk4_step
from support import random_model


MODELS = {
    'default': ArmModel(),
    'random1': random_model(1),
    'random2': random_model(2),
    'random3': random_model(3),
}


def random_states(n, seed=0, scale=3.0):
    """Draw n random (q, dq, ddq) rows, shape (n, 2) each."""
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-scale, scale, (n, 2)),
            rng.uniform(-scale, scale, (n, 2)))


@pytest.mark.parametrize('name', MODELS)
def test_inertia_matrix_symmetric_positive_definite(name):
    """D(q) is symmetric with positive eigenvalues for many random q."""
    model = MODELS[name]
    q, _, _ = random_states(500, seed=11)
    for qi in q:
        D = model.D(qi)
        assert D.shape == (2, 2)
        np.testing.assert_array_equal(D, D.T)
        assert np.all(np.linalg.eigvalsh(D) > 0)


@pytest.mark.parametrize('name', MODELS)
def test_inertia_matrix_batch_matches_single(name):
    """D of a batch of states is the stack of D of each state."""
    model = MODELS[name]
    q, _, _ = random_states(20, seed=12)
    batch = model.D(q)
    assert batch.shape == (20, 2, 2)
    for i, qi in enumerate(q):
        np.testing.assert_allclose(batch[i], model.D(qi), rtol=1e-14, atol=0)


@pytest.mark.parametrize('name', MODELS)
def test_ddot_minus_2c_is_skew_symmetric(name):
    """N = D'(q, q') - 2 C(q, q') satisfies N + N^T = 0, D' the time derivative along q'."""
    model = MODELS[name]
    q, dq, _ = random_states(100, seed=13)
    h = 1e-30
    for qi, dqi in zip(q, dq):
        # complex-step derivative of D along q': exact to rounding
        D_dot = np.imag(model.D(qi + 1j * h * dqi)) / h
        N = D_dot - 2 * model.C(qi, dqi)
        scale = np.max(np.abs(D_dot)) + np.max(np.abs(model.C(qi, dqi)))
        assert scale > 0
        np.testing.assert_allclose(N + N.T, 0, atol=1e-13 * scale)


@pytest.mark.parametrize('name', MODELS)
def test_coriolis_matrix_times_velocity_is_cdq(name):
    """C(q, q') q' equals Cdq(q, q'), single states and batches."""
    model = MODELS[name]
    q, dq, _ = random_states(50, seed=14)
    np.testing.assert_allclose(np.einsum('nij,nj->ni', model.C(q, dq), dq), model.Cdq(q, dq),
                               rtol=1e-12, atol=1e-15)
    for qi, dqi in zip(q, dq):
        np.testing.assert_allclose(model.C(qi, dqi) @ dqi, model.Cdq(qi, dqi), rtol=1e-12,
                                   atol=1e-15)


@pytest.mark.parametrize('name', MODELS)
def test_gravity_is_gradient_of_potential_energy(name):
    """G(q) equals the central finite-difference gradient of potential_energy."""
    model = MODELS[name]
    q, _, _ = random_states(100, seed=15)
    h = 1e-6
    for qi in q:
        grad = [(model.potential_energy(qi + h * ej) - model.potential_energy(qi - h * ej))
                / (2 * h) for ej in np.eye(2)]
        np.testing.assert_allclose(model.G(qi), grad, rtol=1e-7, atol=1e-9)


def test_gravity_vanishes_hanging_down_and_is_largest_stretched_out():
    """G = 0 with the arm hanging straight down; G1 is maximal with the arm horizontal."""
    model = ArmModel()
    np.testing.assert_allclose(model.G(np.array([-np.pi / 2, 0.0])), 0, atol=1e-15)
    m1, m2 = model.m
    L1, _ = model.L
    lc1, lc2 = model.lc
    g = model.g
    np.testing.assert_allclose(model.G(np.array([0.0, 0.0])),
                               [(m1 * lc1 + m2 * (L1 + lc2)) * g, m2 * lc2 * g], rtol=1e-14)


@pytest.mark.parametrize('name', ['default', 'random1', 'random2'])
def test_energy_conserved_without_friction(name):
    """With b = fc = 0 and tau = 0, T + P drifts below 1e-6 relative over 10 s of 1 kHz RK4."""
    base = MODELS[name]
    model = ArmModel(L=base.L, m=base.m, I=base.I, lc=base.lc, b=(0.0, 0.0), fc=(0.0, 0.0),
                     g=base.g)
    q, dq, dt = np.array([0.4, -0.9]), np.array([1.5, -2.0]), 1e-3
    energy, kinetic = [], []
    for _ in range(10000):
        q, dq = rk4_step(model, q, dq, np.zeros(2), dt)
        kinetic.append(model.kinetic_energy(q, dq))
        energy.append(kinetic[-1] + model.potential_energy(q))
    energy, kinetic = np.array(energy), np.array(kinetic)
    E0 = (model.kinetic_energy(np.array([0.4, -0.9]), np.array([1.5, -2.0]))
          + model.potential_energy(np.array([0.4, -0.9])))
    # the motion is not trivial: kinetic and potential energy are exchanged
    assert np.ptp(kinetic) > 0.1 * abs(E0)
    assert np.max(np.abs(energy - E0)) < 1e-6 * abs(E0)


@pytest.mark.parametrize('fc', [(0.0, 0.0), (0.05, 0.02)])
def test_friction_dissipates_energy(fc):
    """With friction and tau = 0, T + P never increases along the motion."""
    model = ArmModel(fc=fc)
    q, dq = np.array([0.4, -0.9]), np.array([1.5, -2.0])
    E = [model.kinetic_energy(q, dq) + model.potential_energy(q)]
    for _ in range(2000):
        q, dq = rk4_step(model, q, dq, np.zeros(2), 1e-3)
        E.append(model.kinetic_energy(q, dq) + model.potential_energy(q))
    assert np.all(np.diff(E) <= 1e-12)
    assert E[-1] < E[0] - 1e-3


def model_with_coulomb(name):
    """Make the named model with Coulomb friction fc > 0."""
    base = MODELS[name]
    return ArmModel(L=base.L, m=base.m, I=base.I, lc=base.lc, b=base.b, fc=(0.07, 0.03),
                    g=base.g)


def tau_from_parts(model, q, dq, ddq):
    """D q'' + C q' + F + G from the separate methods."""
    return (np.einsum('...ij,...j->...i', model.D(q), ddq) + model.Cdq(q, dq) + model.F(dq)
            + model.G(q))


@pytest.mark.parametrize('name', MODELS)
def test_inverse_dynamics_matches_parts(name):
    """inverse_dynamics = D q'' + C q' + F + G, single states and a batch, fc > 0."""
    model = model_with_coulomb(name)
    q, dq, ddq = random_states(50, seed=16)
    dq[0] = 0.0    # Coulomb friction at rest is zero
    batch = model.inverse_dynamics(q, dq, ddq)
    assert batch.shape == (50, 2)
    np.testing.assert_allclose(batch, tau_from_parts(model, q, dq, ddq), rtol=1e-12, atol=1e-14)
    for i in range(len(q)):
        single = model.inverse_dynamics(q[i], dq[i], ddq[i])
        assert single.shape == (2,)
        np.testing.assert_allclose(single, tau_from_parts(model, q[i], dq[i], ddq[i]),
                                   rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(batch[i], single, rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize('name', MODELS)
def test_forward_dynamics_solves_equation_of_motion(name):
    """forward_dynamics q'' satisfies D q'' + C q' + F + G = tau, single states and a batch."""
    model = model_with_coulomb(name)
    q, dq, tau = random_states(50, seed=17, scale=2.0)
    dq[0] = 0.0
    batch = model.forward_dynamics(q, dq, tau)
    assert batch.shape == (50, 2)
    np.testing.assert_allclose(tau_from_parts(model, q, dq, batch), tau, rtol=1e-10, atol=1e-12)
    for i in range(len(q)):
        single = model.forward_dynamics(q[i], dq[i], tau[i])
        assert single.shape == (2,)
        np.testing.assert_allclose(tau_from_parts(model, q[i], dq[i], single), tau[i],
                                   rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(batch[i], single, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize('name', MODELS)
def test_forward_and_inverse_dynamics_are_inverses(name):
    """forward_dynamics(q, q', inverse_dynamics(q, q', q'')) returns q''."""
    model = model_with_coulomb(name)
    q, dq, ddq = random_states(50, seed=18)
    np.testing.assert_allclose(model.forward_dynamics(q, dq, model.inverse_dynamics(q, dq, ddq)),
                               ddq, rtol=1e-9, atol=1e-11)


@pytest.mark.parametrize('param', ['L', 'm', 'I', 'lc'])
@pytest.mark.parametrize('value', [(0.1, 0.0), (-0.1, 0.1), (0.1, float('nan'))])
def test_model_refuses_non_positive_parameters(param, value):
    """Refuse a length, mass, inertia or com that is not positive, naming it (ValueError)."""
    with pytest.raises(ValueError, match=rf'\b{param}\b'):
        ArmModel(**{param: value})


@pytest.mark.parametrize('param', ['b', 'fc'])
def test_model_refuses_negative_friction(param):
    """Refuse a negative friction coefficient, naming it (ValueError)."""
    with pytest.raises(ValueError, match=rf'\b{param}\b'):
        ArmModel(**{param: (0.1, -0.01)})


# ---------------------------------------------------------------------------------------------
# URDF

URDF_MODELS = {
    # the default model computes lc = L / 2 itself
    'default': ArmModel(b=(0.0, 0.0)),
    'explicit_lc': ArmModel(lc=(0.0475, 0.05), b=(0.0, 0.0)),
    'random1': random_model(21, b=(0.0, 0.0), fc=(0.0, 0.0)),
    'random2': random_model(22, b=(0.0, 0.0), fc=(0.0, 0.0)),
}


def floats(text):
    """Read the whitespace-separated numbers of a URDF attribute."""
    return np.array([float(v) for v in text.split()])


def parse_urdf(text):
    """Joints of the URDF in chain order: name, origin, rpy, axis, child's mass, com, inertia."""
    root = ET.fromstring(text)
    links = {link.get('name'): link for link in root.findall('link')}
    chain = []
    for joint in root.findall('joint'):
        inertial = links[joint.find('child').get('link')].find('inertial')
        i = {k: float(v) for k, v in inertial.find('inertia').attrib.items()}
        Rc = rpy_matrix(floats(inertial.find('origin').get('rpy')))
        chain.append(dict(
            name=joint.get('name'), type=joint.get('type'),
            parent=joint.find('parent').get('link'), child=joint.find('child').get('link'),
            xyz=floats(joint.find('origin').get('xyz')),
            rpy=floats(joint.find('origin').get('rpy')),
            axis=floats(joint.find('axis').get('xyz')),
            mass=float(inertial.find('mass').get('value')),
            com=floats(inertial.find('origin').get('xyz')),
            inertia=Rc @ np.array([[i['ixx'], i['ixy'], i['ixz']], [i['ixy'], i['iyy'], i['iyz']],
                                   [i['ixz'], i['iyz'], i['izz']]]) @ Rc.T))
    return root, chain


def rotation(axis, angle):
    """Rotation matrix of `angle` about the unit vector `axis` (Rodrigues)."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rpy_matrix(rpy):
    """URDF fixed-axis roll-pitch-yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return rotation([0, 0, 1], y) @ rotation([0, 1, 0], p) @ rotation([1, 0, 0], r)


def rne(chain, q, dq, ddq, g=9.81):
    """Joint torques of a serial chain by recursive Newton-Euler, gravity along -z."""
    n = len(chain)
    R = [rpy_matrix(j['rpy']) @ rotation(j['axis'], q[i]) for i, j in enumerate(chain)]
    w, dw, a = np.zeros(3), np.zeros(3), np.array([0.0, 0.0, g])   # base accelerates up
    forces, torques = [], []
    for i, j in enumerate(chain):
        z, Rt = j['axis'] / np.linalg.norm(j['axis']), R[i].T
        a = Rt @ (a + np.cross(dw, j['xyz']) + np.cross(w, np.cross(w, j['xyz'])))
        w_parent = Rt @ w
        w = w_parent + z * dq[i]
        dw = Rt @ dw + z * ddq[i] + np.cross(w_parent, z * dq[i])
        c = j['com']
        a_c = a + np.cross(dw, c) + np.cross(w, np.cross(w, c))
        forces.append(j['mass'] * a_c)
        torques.append(j['inertia'] @ dw + np.cross(w, j['inertia'] @ w))
    tau, f, nm = np.zeros(n), np.zeros(3), np.zeros(3)
    for i in reversed(range(n)):
        j = chain[i]
        if i + 1 < n:
            f_child, n_child = R[i + 1] @ f, R[i + 1] @ nm
            p_child = chain[i + 1]['xyz']
        else:
            f_child = n_child = p_child = np.zeros(3)
        f = forces[i] + f_child
        nm = torques[i] + n_child + np.cross(j['com'], forces[i]) + np.cross(p_child, f_child)
        tau[i] = nm @ (j['axis'] / np.linalg.norm(j['axis']))
    return tau


@pytest.mark.parametrize('name', URDF_MODELS)
def test_urdf_structure_and_parameters(name):
    """urdf() is XML with two continuous joints named as asked and the model's masses, com, I."""
    model = URDF_MODELS[name]
    root, chain = parse_urdf(model.urdf(joints=('shoulder', 'elbow')))
    assert root.tag == 'robot'
    assert [j['name'] for j in chain] == ['shoulder', 'elbow']
    assert [j['type'] for j in chain] == ['continuous', 'continuous']
    assert chain[1]['parent'] == chain[0]['child']
    for i, j in enumerate(chain):
        assert j['mass'] == pytest.approx(model.m[i], rel=1e-15)
        np.testing.assert_allclose(j['com'], [model.lc[i], 0, 0], rtol=1e-15)
        assert j['inertia'][1, 1] == pytest.approx(model.I[i], rel=1e-15)
    np.testing.assert_allclose(chain[1]['xyz'], [model.L[0], 0, 0], rtol=1e-15)


@pytest.mark.parametrize('name', URDF_MODELS)
def test_urdf_newton_euler_matches_inverse_dynamics(name):
    """Recursive Newton-Euler on the parsed URDF gives model.inverse_dynamics (b = fc = 0)."""
    model = URDF_MODELS[name]
    _, chain = parse_urdf(model.urdf())
    q, dq, ddq = random_states(30, seed=23)
    for i in range(len(q)):
        np.testing.assert_allclose(rne(chain, q[i], dq[i], ddq[i], model.g),
                                   model.inverse_dynamics(q[i], dq[i], ddq[i]),
                                   rtol=1e-9, atol=1e-9)


def test_urdf_positive_angle_raises_the_link():
    """In the URDF frame a positive q1 lifts link 1's centre of mass (+z), as in the model."""
    _, chain = parse_urdf(ArmModel(lc=(0.0475, 0.05)).urdf())
    j = chain[0]
    com = rpy_matrix(j['rpy']) @ rotation(j['axis'], 0.3) @ j['com'] + j['xyz']
    assert com[2] > 0
    assert com[2] == pytest.approx(0.0475 * np.sin(0.3), rel=1e-12)


def test_payload_is_a_point_mass_at_the_tip_of_link_2():
    """with_payload(mp): G and the kinetic energy grow by those of a point mass at the tip."""
    rng = np.random.default_rng(11)
    arm = ArmModel()
    loaded = arm.with_payload(0.2)
    L1, L2 = arm.L
    for _ in range(20):
        q, dq = rng.uniform(-3, 3, 2), rng.uniform(-2, 2, 2)
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        np.testing.assert_allclose(loaded.G(q) - arm.G(q),
                                   0.2 * arm.g * np.array([L1 * c1 + L2 * c12, L2 * c12]),
                                   atol=1e-12)
        J = np.array([[-L1 * np.sin(q[0]) - L2 * np.sin(q[0] + q[1]), -L2 * np.sin(q[0] + q[1])],
                      [L1 * c1 + L2 * c12, L2 * c12]])
        v = J @ dq
        np.testing.assert_allclose(loaded.kinetic_energy(q, dq) - arm.kinetic_energy(q, dq),
                                   0.5 * 0.2 * v @ v, atol=1e-12)
    assert arm.with_payload(0.0) is arm
    with pytest.raises(ValueError, match='payload'):
        arm.with_payload(-0.1)
