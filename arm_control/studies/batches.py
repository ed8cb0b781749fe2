"""
Build B scenarios of one arm as one batch: the plant of each its own, the controller shared.

Each scenario is the plant's parameters with some replaced (the masses, a payload, friction,
the actuator and sensor effects, the initial state): what `builders.build_plant` builds from
them, one at a time, `batch` builds for the B of them at once, to be stepped together by
`simulate.simulate`. Its numbers are those of the single runs (the tests check 1e-9).

The arm's model of the batch: on the source's arm the closed form stacked (`ArmModel.stack`,
the batch `tune` runs); on a URDF arm `tree_batch.TreeBatch`, RNEA and CRBA compiled by numba
over the batch (imported in the functions that build one: numba takes a second to import, and
`arm-control simulate`, which imports this module, never runs a batch). The controller's law is
the one of its parameters, its model taking the B states.
What differs between the scenarios may only be what a plant's model and effects take per
scenario: the rest (rate, substeps, gravity, torque limits, backlash contact, commands in
torque) is the same for all, and a batch that varies it is refused naming the parameter.
"""

from functools import partial

import numpy as np

from ..configure import builders
from ..messages import cdr
from ..model.closed_form import ArmModel
from ..reference.sample import Sample
from ..sim import arm_plant, effects
from . import offline

# the plant's parameters that a batch's scenarios may each give their own
PER_SCENARIO = ('arm.mass_scale', 'arm.payload', 'arm.b', 'arm.fc', 'deadzone', 'backlash.gap',
                'sensor.resolution', 'sensor.position_noise', 'sensor.velocity_noise',
                'sensor.seed', 'initial_position', 'initial_velocity')


class Stacked:
    """
    B references, one per scenario, sampled together.

    Parameters
    ----------
    references : sequence
        Anything with `sample(t)` giving a `Sample` of shape (n,), one per scenario.

    Attributes
    ----------
    batch_shape : tuple
        (B,).
    times_at_once : bool
        Whether every reference's `sample` takes an array of times (`signals.sample_run`).

    """

    def __init__(self, references):
        self.references = list(references)
        self.batch_shape = (len(self.references),)
        self.times_at_once = all(getattr(r, 'times_at_once', False) for r in self.references)

    def sample(self, t):
        """
        Sample every scenario's reference at t.

        Parameters
        ----------
        t : float or ndarray, shape (m, 1, 1)
            Time (s), or m times when `times_at_once`.

        Returns
        -------
        Sample
            q_d, q_d', q_d'' of shape (B, n) (or (m, B, n)) and the effort (or None when none
            has one).

        """
        samples = [r.sample(t) for r in self.references]
        join = np.stack if np.ndim(t) == 0 else partial(np.concatenate, axis=-2)
        effort = None if all(s.effort is None for s in samples) else join(
            [np.zeros_like(s.q) if s.effort is None else s.effort for s in samples])
        return Sample(*(join(x) for x in zip(*(s[:3] for s in samples))), effort)


def _shared(values, names):
    """Refuse scenarios that differ in a parameter the batch takes once, naming it."""
    for name in names:
        different = {repr(v[name]) for v in values}
        if len(different) > 1:
            raise ValueError(f'{name}: the scenarios of a batch share it (one value each: '
                             f'{", ".join(sorted(different))})')


def batch_model(plants):
    """
    Give the B plants' arms as one batched model.

    Parameters
    ----------
    plants : sequence of schema.Params
        The scenarios' plant parameters, of one arm.

    Returns
    -------
    closed_form.ArmModel or tree_batch.TreeBatch
        The arms, batch shape (B,).

    """
    first = builders.build_model(plants[0])
    if isinstance(first, ArmModel):
        return ArmModel.stack([first] + [builders.build_model(p) for p in plants[1:]])
    from ..model.tree_batch import TreeBatch
    nominal = builders.build_model(plants[0].replace({'arm.mass_scale': 1.0,
                                                      'arm.payload': 0.0}))
    return TreeBatch(nominal, [p.arm.mass_scale for p in plants],
                     [p.arm.payload for p in plants], [p.arm.b for p in plants],
                     [p.arm.fc for p in plants])


def batch_plant(plants):
    """
    Build the B plants as one `arm_plant.Plant` of batch shape (B,).

    Parameters
    ----------
    plants : sequence of schema.Params
        The scenarios' plant parameters: of one arm, differing only in PER_SCENARIO.

    Returns
    -------
    arm_plant.Plant
        The plants at their initial states.

    Raises
    ------
    ValueError
        Voltage commands, or scenarios that differ in a parameter not in PER_SCENARIO.

    """
    p = plants[0]
    if p.command_interface != 'effort':
        raise ValueError('command_interface: a batch takes effort commands (the motors of '
                         'voltage commands are not batched)')
    values = [q.to_dict() for q in plants]
    _shared(values, sorted(set(values[0]) - set(PER_SCENARIO)))
    model, n = batch_model(plants), len(p.joints)
    column = {name: np.array([v[name] for v in values], float) for name in PER_SCENARIO}
    q0 = column['initial_position']
    gap = column['backlash.gap']
    sensor = column['sensor.resolution'], column['sensor.position_noise'], column[
        'sensor.velocity_noise']
    limits = None
    if p.joint_limits:
        limits = effects.JointLimits.for_model(model, q0)
    return arm_plant.Plant(
        model, q0, column['initial_velocity'], p.substeps,
        deadzone=column['deadzone'] if column['deadzone'].any() else None,
        backlash=effects.Backlash(gap, p.backlash.stiffness, p.backlash.damping,
                                  p.backlash.inertia) if gap.any() else None,
        sensor=effects.Sensors(*sensor, column['sensor.seed'].astype(int), n)
        if any(x.any() for x in sensor) else None,
        limits=limits)


def batch_law(controller):
    """
    Give the controller's law with its model taking a batch of states.

    Parameters
    ----------
    controller : builders.Built
        The controller's parameters, validated (`validation.build`).

    Returns
    -------
    independent_joint.PD, PID, PDG or computed_torque.CTC
        Its law; on a URDF arm built on `TreeBatch` of its model (shared by the scenarios).

    """
    if isinstance(controller.model, ArmModel):
        return controller.law
    from ..model.tree_batch import TreeBatch
    return builders.build_law(controller.p, TreeBatch(controller.model))


def batch_reference(plants, controller_p, reference):
    """
    Give the reference of the B scenarios: shared, or one per start for a trajectory.

    A trajectory is followed from each scenario's initial state, as the controller follows it
    (`offline.followed`); a step or a sine is shared.

    Parameters
    ----------
    plants : sequence of schema.Params
        The scenarios' plant parameters.
    controller_p : schema.Params
        The controller's parameters (its joints).
    reference : builders.Built
        The reference's parameters and what they build.

    Returns
    -------
    reference.Step, reference.Sine, reference.Trajectory or Stacked
        What the B scenarios follow.

    """
    if reference.p.kind != 'trajectory':
        return offline.reference_of(reference)
    msg = cdr.JointTrajectory(0, reference.p.joints, *reference.points)
    starts = {}
    for p in plants:
        key = (tuple(p.initial_position), tuple(p.initial_velocity))
        if key not in starts:
            starts[key] = offline.followed(msg, controller_p.joints, *key)
    if len(starts) == 1:
        return next(iter(starts.values()))
    return Stacked(starts[(tuple(p.initial_position), tuple(p.initial_velocity))]
                   for p in plants)
