"""The batched RNEA and CRBA against Pinocchio's, arm by arm of the batch."""

import numpy as np
import pytest
from numba import njit

from arm_control import robots
from arm_control.model import tree_batch
from arm_control.model.tree_batch import TreeBatch
from arm_control.model.urdf import UrdfModel
from support import GRIPPER

ARMS = {'ur5_like': lambda: robots.load('ur5_like'),
        'planar_3dof': lambda: robots.load('planar_3dof'),
        'gripper': lambda: UrdfModel(GRIPPER.replace('MIMIC', ''))}


@pytest.mark.parametrize('name', ARMS)
def test_each_arm_of_the_batch_is_pinocchios_variant(name):
    arm, rng, B = ARMS[name](), np.random.default_rng(3), 4
    scale, payload = rng.uniform(0.5, 1.5, B), rng.uniform(0.0, 2.0, B)
    b, fc = rng.uniform(0.0, 0.5, (B, arm.n)), rng.uniform(0.0, 0.2, (B, arm.n))
    batch = TreeBatch(arm, scale, payload, b, fc)
    q, dq, x = (rng.normal(size=(B, arm.n)) for _ in range(3))
    for i in range(B):
        single = arm.with_mass_scale(scale[i]).with_payload(payload[i])
        single = single.with_friction(b[i], fc[i])
        for what, args in (('D', (q,)), ('G', (q,)), ('Cdq', (q, dq)), ('V', (q, dq)),
                           ('inverse_dynamics', (q, dq, x)), ('forward_dynamics', (q, dq, x))):
            expected = getattr(single, what)(*(a[i] for a in args))
            np.testing.assert_allclose(getattr(batch, what)(*args)[i], expected, rtol=1e-12,
                                       atol=1e-12 * np.max(np.abs(expected)), err_msg=what)


@pytest.mark.parametrize('per_arm', ['mass_scale', 'b'])
def test_a_figure_given_once_holds_for_every_arm_of_the_batch(per_arm):
    """One figure per arm and the others once: each arm has its own and the shared ones."""
    arm = robots.load('planar_3dof').with_friction([0.3, 0.2, 0.1], [0.05, 0.04, 0.03])
    values = {'mass_scale': [0.8, 1.0, 1.2, 1.4],
              'b': [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9], [1.0, 1.1, 1.2]]}
    batch = TreeBatch(arm, **{per_arm: values[per_arm]})
    q, dq, tau = (np.random.default_rng(1).normal(size=(4, 3)) for _ in range(3))
    for i, value in enumerate(values[per_arm]):
        single = (arm.with_mass_scale(value) if per_arm == 'mass_scale' else
                  arm.with_friction(value, arm.fc))
        np.testing.assert_allclose(batch.forward_dynamics(q, dq, tau)[i],
                                   single.forward_dynamics(q[i], dq[i], tau[i]), rtol=1e-12)
        np.testing.assert_allclose(batch.V(q, dq)[i], single.V(q[i], dq[i]), rtol=1e-12)


def test_a_shared_model_takes_one_state_or_a_batch():
    arm = robots.load('ur5_like')
    shared, q = TreeBatch(arm), np.linspace(-1.0, 1.0, 12).reshape(2, 6)
    assert shared.batch_shape == ()
    np.testing.assert_allclose(shared.G(q[1]), arm.G(q[1]), atol=1e-12)
    np.testing.assert_allclose(shared.G(q)[1], arm.G(q[1]), atol=1e-12)


def test_an_arm_whose_state_is_not_finite_does_not_spoil_the_others():
    arm = robots.load('planar_3dof')
    q = np.array([[0.1, 0.2, 0.3], [np.nan, 0.0, 0.0]])
    ddq = TreeBatch(arm, [1.0, 1.0]).forward_dynamics(q, np.zeros_like(q), np.zeros_like(q))
    np.testing.assert_allclose(ddq[0], arm.forward_dynamics(q[0], np.zeros(3), np.zeros(3)))
    assert np.isnan(ddq[1]).all()


def test_bad_figures_and_mimic_joints_are_refused_naming_them():
    arm = robots.load('planar_3dof')
    with pytest.raises(ValueError, match='mass_scale'):
        TreeBatch(arm, [1.0, -0.5])
    with pytest.raises(ValueError, match='b and fc'):
        TreeBatch(arm, b=[0.1, 0.2])
    mimic = UrdfModel(GRIPPER.replace('MIMIC', '<mimic joint="left"/>'))
    with pytest.raises(ValueError, match='mimic joints.*right'):
        TreeBatch(mimic)


def test_a_kernel_compiles_where_numba_has_no_place_for_its_cache():
    """A kernel compiles where numba, finding no place for its cache, refuses cache=True."""
    namespace = {}
    exec(compile('def twice(x):\n    return 2.0 * x\n', '<no file>', 'exec'), namespace)
    with pytest.raises(RuntimeError, match='no locator'):
        njit(cache=True)(namespace['twice'])
    assert tree_batch._cached(namespace['twice'])(1.5) == 3.0
