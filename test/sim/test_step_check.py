"""The plant's RK4 step check: the textbook limits, and steps it refuses do diverge."""

import numpy as np
import pytest

from arm_control.configure import builders, validation
from arm_control.params import declarations, schema
from arm_control.sim import step_check
from arm_control.params.schema import ConfigError

P = schema.defaults(declarations.PLANT)


def test_rk4_stability_limits_are_the_textbook_ones():
    """RK4 is stable on the real axis to lambda h = -2.785 and the imaginary one to 2.828."""
    for mode, limit in ((-1.0, 2.785), (1j, 2 * np.sqrt(2))):
        assert step_check.growth(np.array([mode]), 0.999 * limit)[0] <= 1.0
        assert step_check.growth(np.array([mode]), 1.001 * limit)[0] > 1.0
    assert step_check.growth(np.array([3.0]), 0.5)[0] < 1.0     # a falling arm: not the step's


STIFF = {'tiny_inertia': {'arm.I': [1e-12, 1e-12]},
         'viscous': {'arm.b': [100.0, 100.0]},
         'stiff_backlash': {'backlash.gap': [0.01, 0.01], 'backlash.stiffness': 1e6},
         'strong_back_emf': {'command_interface': 'voltage', 'motor.Km': [2.0, 2.0]},
         'fast_spin': {'arm.tau_max': 1e4}}     # tau_max / b = 6e4 rad/s: C q' makes it stiff


@pytest.mark.parametrize('case', list(STIFF))
def test_a_step_the_check_refuses_diverges_and_the_substeps_it_names_do_not(case):
    """
    The plant the check refuses does blow up in the simulation under commands at its limit.

    With the substeps its reason names the check passes and the same run stays finite.
    """
    with pytest.raises(ConfigError) as err:
        validation.change(declarations.PLANT, P, STIFF[case])
    reason = str(err.value)
    assert reason.startswith(', '.join(STIFF[case])) and 'substeps' in reason
    needed = int(reason.split('substeps ')[2].split()[0])
    assert needed > 1

    def finite(substeps, share):
        """Whether 500 steps under +-share of the limit (alternating) stay finite."""
        plant = builders.build_plant(P.replace({**STIFF[case], 'substeps': substeps}))
        for k in range(500):
            plant.step(share * plant.limit * np.array([1.0, -1.0]) * (-1) ** (k // 100), 1e-3)
            if not (np.isfinite(plant.q).all() and np.isfinite(plant.dq).all()):
                return False
        return True
    with np.errstate(all='ignore'):
        assert not (finite(1, 0.0) and finite(1, 1.0))
    validation.change(declarations.PLANT, P, {**STIFF[case], 'substeps': needed})
    assert finite(needed, 0.0) and finite(needed, 1.0)


def test_coulomb_friction_beyond_the_drive_is_refused_and_at_the_drive_runs():
    """
    Friction above the drive's torque is refused naming arm.fc; such a plant diverges.

    At the drive's torque, on an arm four times lighter, the run under the limit stays finite.
    """
    heavy = {'arm.fc': [1e5, 1e5], 'arm.mass_scale': 0.25}
    with pytest.raises(ConfigError, match=r'^arm\.fc: Coulomb friction'):
        validation.change(declarations.PLANT, P, heavy)
    for fc, finite in (([1e5, 1e5], False), ([1.18, 1.18], True)):
        plant = builders.build_plant(P.replace({**heavy, 'arm.fc': fc}))
        with np.errstate(all='ignore'):
            for k in range(200):
                plant.step(plant.limit * np.array([1.0, -1.0]) * (-1) ** (k // 50), 1e-3)
        assert bool(np.isfinite(plant.dq).all()) is finite
    validation.change(declarations.PLANT, P, {**heavy, 'arm.fc': [1.18, 1.18]})
