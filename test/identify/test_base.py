"""The regressor is the arm's inverse dynamics; its base parameters carry all of theta."""

import numpy as np
import pytest

from arm_control import robots
from arm_control.identify import base as bases
from arm_control.identify import regressor
from arm_control.model.closed_form import ArmModel
from arm_control.model.urdf import UrdfModel
from support import GRIPPER, PALM

ARMS = {'source_2dof': ArmModel(b=(0.24, 0.16), fc=(0.05, 0.02)).urdf(),
        'planar_3dof': robots.urdf('planar_3dof'), 'ur5_like': robots.urdf('ur5_like'),
        'gripper': GRIPPER.replace('MIMIC', '').replace('</robot>', PALM),
        # the right finger follows the left: its columns folded into the left's, J^T Y
        'gripper_mimic': GRIPPER.replace('MIMIC', '<mimic joint="left" multiplier="-0.5" '
                                                  'offset="0.03"/>').replace('</robot>', PALM)}


@pytest.mark.parametrize('name', ARMS)
def test_the_regressor_gives_the_inverse_dynamics_and_the_base_parameters_all_of_it(name):
    """W theta = RNEA + friction; W theta = W_i beta at other states than the base's."""
    model = UrdfModel(ARMS[name])
    theta = regressor.standard_parameters(model)
    rng = np.random.default_rng(3)
    q, dq, ddq = bases.random_states(model, 20, seed=11)
    W = regressor.regressor(model, q, dq, ddq)
    tau = np.array([model.inverse_dynamics(*s) for s in zip(q, dq, ddq)]).ravel()
    assert np.allclose(W @ theta, tau, rtol=0, atol=1e-10 * np.abs(tau).max())
    base = bases.base_parameters(model)
    other = rng.normal(size=theta.size)           # any theta: the identity is structural
    assert np.allclose(W @ other, base.columns(W) @ base.of(other), rtol=0,
                       atol=1e-9 * np.abs(W @ other).max())
    assert base.count < theta.size and len(base.labels()) == base.count
    assert np.linalg.matrix_rank(base.columns(W)) == base.count


def test_a_variant_of_an_arm_with_a_mimic_joint_has_its_own_regressor():
    """Another gravity and masses: the free tree the regressor runs on follows the variant."""
    model = UrdfModel(ARMS['gripper_mimic']).with_gravity(3.0).with_mass_scale(1.3)
    q, dq, ddq = bases.random_states(model, 10, seed=2)
    tau = np.array([model.inverse_dynamics(*s) for s in zip(q, dq, ddq)]).ravel()
    W = regressor.regressor(model, q, dq, ddq)
    assert np.allclose(W @ regressor.standard_parameters(model), tau, rtol=0,
                       atol=1e-10 * np.abs(tau).max())
