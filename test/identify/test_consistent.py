"""The consistent set: every physical condition, the estimate's torque, and a URDF of it."""

import numpy as np
import pinocchio as pin
import pytest

from arm_control.configure import arms
from arm_control.identify import base as bases
from arm_control.identify import consistent, estimate, regressor, urdf_out
from arm_control.model.urdf import UrdfModel
from arm_control.params.schema import Params
from support import identification_runs

LINK = np.array([1.0, 0.1, 0.0, 0.0, 0.02, 0.0, 0.03, 0.0, 0.0, 0.04])   # consistent


@pytest.mark.parametrize('robot, amplitude, factor, within', [
    ('source_2dof', 1.0, 1.3, 1e-7), ('source_2dof', 1.0, 0.5, 1e-7),
    ('planar_3dof', 0.8, 1.3, 1e-7), ('planar_3dof', 0.8, 0.5, 1e-5)])
def test_from_a_wrong_urdf_the_consistent_set_predicts_the_estimates_torque(
        robot, amplitude, factor, within):
    """
    Masses and inertias of the URDF 30 % high or 50 % low: the set is consistent, close to it.

    Each joint's torque within 1e-7 of the estimate's RMS (the issue asks 1e-4); planar_3dof
    from 50 % low within 1e-5 (measured 1.1e-6; the problem is not convex,
    docs/identification.md).
    """
    model, theta, (fit, held_out) = identification_runs(robot, amplitude)
    base = bases.base_parameters(model)
    result = estimate.identify(model, [estimate.samples(model, *fit)], base)
    wrong = theta.copy()
    wrong[:10 * model.n] *= factor
    found = consistent.consistent(result, wrong, model.n)
    assert consistent.conditions(found, model.link_names) == []
    check = estimate.samples(model, *held_out)
    unconstrained = result.predict(check)
    difference = (base.columns(check.W) @ base.of(found)).reshape(unconstrained.shape) \
        - unconstrained
    rms = np.sqrt((unconstrained ** 2).mean(0))
    assert np.all(np.sqrt((difference ** 2).mean(0)) < within * rms)


def test_the_conditions_name_what_a_link_breaks():
    """A negative mass, the triangle inequality broken; log-Cholesky is Pinocchio's."""
    heavy_inside = LINK.copy()
    heavy_inside[4] = 0.1                       # Ixx > Iyy + Izz about the centre of mass
    negative = LINK * -1
    assert consistent.conditions(np.r_[LINK, LINK], ['a', 'b']) == []
    broken = consistent.conditions(np.r_[negative, heavy_inside], ['a', 'b'])
    assert broken[0].startswith('a: mass -1') and 'b:' in broken[1] and \
        'triangle' in broken[1]
    rod = np.array([1.0, 0.0, 0.0, 0.0, -5e-19, 0.0, 0.02, 0.0, 0.0, 0.02])  # Ixx 0, rounded
    assert consistent.conditions(rod, ['rod']) == []
    rod[4] = -1e-9                                  # a moment below 0 beyond rounding
    assert consistent.conditions(rod, ['rod'])[0].startswith('rod: principal moments')
    back = pin.LogCholeskyParameters(consistent.log_cholesky(LINK)).toDynamicParameters()
    assert np.allclose(back, LINK, rtol=1e-12, atol=1e-15)


def test_the_identified_urdf_is_the_arm_of_its_parameters(tmp_path):
    """--robot FILE takes the written URDF; its theta is the one written."""
    model, theta, _ = identification_runs('planar_3dof', 0.8)
    text = arms.arm_of(Params({'robot': 'planar_3dof'})).urdf
    theta = theta * np.r_[np.full(10 * model.n, 1.1), np.full(2 * model.n, 2.0)]
    path = tmp_path / 'identified.urdf'
    path.write_text(urdf_out.identified_urdf(text, UrdfModel(text), theta))
    arm = arms.arm_of(Params({'robot': str(path)}))
    assert np.allclose(regressor.standard_parameters(arm.model), theta, rtol=1e-12, atol=1e-15)
