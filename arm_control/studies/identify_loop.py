"""
The loop closed on an identified arm: CTC with the nominal URDF, the identified one, the true one.

The plant is the true arm: the nominal one carrying a payload at its last link and its links'
masses and inertias scaled (`arm.payload`, `arm.mass_scale`, the plant's alone). CTC with the
nominal model follows excitation series (`identification.write_excitation`), each run
recorded as a bag of the plant's joint_states; the arm is identified from the first bag
(`identification.identify`), checked on the second when there is one, and the URDF of its
consistent parameters written. Then CTC follows the tracked series with each model in turn:
the nominal URDF, the identified one in its place, and the true one (payload and scale
known), and their RMS tracking errors are compared. The runs are the caller's (`study`'s
`record`): offline for `arm-control identify-loop` (`offline_recorder`), over ROS in lockstep
in the demo, whose case is DEMO.
"""

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import robots
from ..configure import validation
from ..params import declarations
from ..identify import derivatives
from . import analysis, identification, offline, plots

MODELS = ('nominal', 'identified', 'true')
LABELS = {'nominal': 'nominal URDF', 'identified': 'identified URDF', 'true': 'true model'}
AT_LEAST = 5.0      # target: nominal over identified error (worst joint) at least this
AT_MOST = 1.5       # target: identified over true error (worst joint) at most this
HARMONICS = 5


@dataclass(frozen=True)
class Case:
    """
    A loop study: the arm, the plant's mismatch and the excitation.

    Parameters
    ----------
    robot : str
        The nominal arm: a shipped arm or a URDF file.
    payload : float, optional
        The plant's payload at its last link (kg), >= 0; the nominal URDF lacks it.
    mass_scale : float, optional
        The plant's links' masses and inertias times this, > 0.
    duration : float, optional
        Each excitation series' length, its period (s).
    seed : int, optional
        The first series' seed (the held-out and tracked ones take the next two).
    held_out : bool, optional
        Identify from one series, check on a second and track a third; False: identify from
        one series and track that one again.
    iterations : int, optional
        The excitation design's iterations at most (`excitation.design`).
    settle : float, optional
        How long each run goes on after its series (s), for the arm to come back to rest: a
        run that ends far from its start has an edge in its spectrum.

    """

    robot: str
    payload: float = 0.1
    mass_scale: float = 1.0
    duration: float = 10.0
    seed: int = 1
    held_out: bool = True
    iterations: int = 10
    settle: float = 1.0


# The demo's: the source's arm with 0.1 kg at its tip, excited 5 s, that series tracked again.
DEMO = Case(robots.SOURCE, duration=5.0, held_out=False, iterations=5)


def parameters(case, base):
    """
    Give the true plant's parameters and the three controllers' (CTC), validated.

    Parameters
    ----------
    case : Case
        The study.
    base : tuple of schema.Params
        The plant's, the controller's and the reference's parameters of the nominal arm,
        completed (`commands.read_all`): the controller's design is kept for every model.

    Returns
    -------
    plant : schema.Params
        The true arm: the nominal one with the case's payload and mass scale.
    nominal_plant : schema.Params
        The plant's parameters without them: the model that is identified.
    controllers : dict of str to schema.Params
        'nominal' (the nominal URDF) and 'true' (payload and scale known): CTC.
    reference : schema.Params
        The reference's (`series` sets its file).

    Raises
    ------
    schema.ConfigError
        A bad value, naming it: a negative payload (arm.payload), a mass scale out of range.
    ValueError
        A duration not above 0 or a settling time below 0.

    """
    plant_p, ctrl_p, ref_p = base
    if not (case.duration > 0 and case.settle >= 0):
        raise ValueError(f'need a duration > 0 and a settling time >= 0, got '
                         f'{case.duration:g} and {case.settle:g} s')
    true = {'arm.payload': case.payload, 'arm.mass_scale': case.mass_scale}
    ctrl_p = ctrl_p.replace({'type': 'ctc'})
    plant = validation.validate(declarations.PLANT, plant_p.replace(true))
    nominal_plant = validation.validate(declarations.PLANT, plant_p.replace(
        {'arm.payload': 0.0, 'arm.mass_scale': 1.0}))
    controllers = {
        'nominal': validation.validate(declarations.CONTROLLER, ctrl_p.replace(
            {'arm.payload': 0.0, 'arm.mass_scale': 1.0})),
        'true': validation.validate(declarations.CONTROLLER, ctrl_p.replace(true))}
    return plant, nominal_plant, controllers, ref_p


def identified_controller(nominal, urdf):
    """
    Give the controller with the identified URDF in place of the nominal one.

    Its design (the controller's own parameters: gains, poles, torque limit) stays the nominal
    controller's, one value per joint where the URDF wants a list; the arm (every `arm.*`) is
    the URDF's: its inertials, the friction of its `<dynamics>`, its effort limits.

    Parameters
    ----------
    nominal : schema.Params
        The nominal controller's parameters.
    urdf : str or pathlib.Path
        The identified URDF.

    Returns
    -------
    schema.Params
        The controller's parameters, validated.

    """
    own = validation.complete(declarations.CONTROLLER, {'robot': str(urdf)})
    shared = {p.name for p in declarations.SHARED}
    design = {k: v for k, v in nominal.to_dict().items() if k in own and k not in shared}
    n = len(nominal.joints)
    design = {k: [v] * n if isinstance(own.to_dict()[k], list) and not isinstance(v, list)
              else v for k, v in design.items()}        # the closed form's one torque limit
    return validation.validate(declarations.CONTROLLER, own.replace(design))


def series(reference, path):
    """
    Give the reference's parameters that follow a trajectory file.

    Parameters
    ----------
    reference : schema.Params
        The reference's parameters.
    path : str or pathlib.Path
        The trajectory file.

    Returns
    -------
    schema.Params
        The reference's, validated.

    """
    return validation.validate(declarations.REFERENCE, reference.replace(
        {'kind': 'trajectory', 'trajectory.file': str(path)}))


def offline_recorder(directory):
    """
    Give a `record` for `study` that runs offline and writes each run as the plant publishes it.

    Parameters
    ----------
    directory : str or pathlib.Path
        Where the bags go, each named as its run.

    Returns
    -------
    callable
        record(name, params, duration) -> (simulate.Run, pathlib.Path of its bag).

    """
    from ..bags import bag_writer

    def record(name, params, duration):
        run = offline.run(*params, duration=duration)
        path = Path(directory) / name
        bag_writer.write_run(path, run, params[0].joints)
        return run, path
    return record


@dataclass
class Loop:
    """
    What the study found.

    Parameters
    ----------
    case : Case
        The study.
    joints : list of str
        The arm's joints.
    runs : dict of str to simulate.Run
        CTC on the tracked series with each of MODELS.
    identified : identification.Identified
        The estimate, and its check on the held-out series if the case has one.
    urdf : pathlib.Path
        The identified URDF written.
    consistent : float
        Its torque's difference from the estimate's (RMS, relative: `identification.write_urdf`).

    """

    case: Case
    joints: list
    runs: dict
    identified: object
    urdf: Path
    consistent: float

    @property
    def rms(self):
        """Give each model's RMS tracking error per joint (rad), by MODELS' names."""
        return {m: np.asarray(analysis.metrics(self.runs[m])['rms_error']) for m in MODELS}

    @property
    def ratios(self):
        """Give nominal over identified and identified over true, worst joint's RMS each."""
        nominal, identified, true = (self.rms[m].max() for m in MODELS)
        return nominal / identified, identified / true

    @property
    def met(self):
        """Tell whether both ratios meet their targets (AT_LEAST and AT_MOST)."""
        gain, cost = self.ratios
        return bool(gain >= AT_LEAST and cost <= AT_MOST)

    def to_dict(self):
        """
        Give the figures as JSON takes them.

        Returns
        -------
        dict
            The case, the RMS errors per joint by model, the ratios and their targets, the
            identification's figures and the URDF.

        """
        gain, cost = self.ratios
        found = self.identified
        out = {'robot': self.case.robot, 'payload': self.case.payload,
               'mass_scale': self.case.mass_scale, 'duration': self.case.duration,
               'seed': self.case.seed, 'held_out': self.case.held_out, 'joints': self.joints,
               'rms_error': {m: v.tolist() for m, v in self.rms.items()},
               'nominal_over_identified': gain, 'identified_over_true': cost,
               'targets': {'nominal_over_identified': AT_LEAST,
                           'identified_over_true': AT_MOST},
               'met': self.met, 'urdf': str(self.urdf),
               'fit_rms': found.estimate.rms.tolist(), 'cutoff_hz': found.estimate.cutoff,
               'relative_rms_to_estimate': self.consistent}
        if found.validation is not None:
            out['validation_rms'] = found.validation.tolist()
        return out

    def text(self):
        """
        Give the figures as the command prints them.

        Returns
        -------
        str
            The table of RMS errors and the two ratios against their targets.

        """
        gain, cost = self.ratios
        c = self.case
        lines = [f'RMS tracking error (rad) of CTC, {c.robot} carrying {c.payload:g} kg and '
                 f'masses x {c.mass_scale:g} that its nominal URDF lacks:',
                 f"  {'model':16s} " + '  '.join(f'{j:>9s}' for j in self.joints)]
        lines += [f'  {LABELS[m]:16s} ' + '  '.join(f'{x:9.3g}' for x in v)
                  for m, v in self.rms.items()]
        lines += [f'nominal / identified (worst joint): {gain:.3g} (target >= {AT_LEAST:g}: '
                  f'{"met" if gain >= AT_LEAST else "NOT met"})',
                  f'identified / true (worst joint): {cost:.3g} (target <= {AT_MOST:g}: '
                  f'{"met" if cost <= AT_MOST else "NOT met"})']
        return '\n'.join(lines)

    def markdown(self):
        """
        Give the figures as a Markdown section (the demo's report).

        Returns
        -------
        str
            A table of RMS errors by model and joint, and the ratios.

        """
        gain, cost = self.ratios
        c = self.case
        tracked = 'a held-out series' if c.held_out else 'the excitation series again'
        rows = [f'| {LABELS[m]} | ' + ' | '.join(f'{x:.3g}' for x in v) + ' |'
                for m, v in self.rms.items()]
        return '\n'.join([
            f'{c.robot} carries {c.payload:g} kg (masses x {c.mass_scale:g}) that its nominal '
            f'URDF lacks. CTC with the nominal URDF followed an excitation series '
            f'({c.duration:g} s, seed {c.seed}), recorded; `arm-control identify` on that bag '
            f'wrote `{self.urdf.name}`, which replaced the nominal URDF in the controller for '
            f'{tracked}. RMS tracking error (rad):', '',
            '| CTC\'s model | ' + ' | '.join(self.joints) + ' |',
            '|---|' + '---|' * len(self.joints), *rows, '',
            f'Nominal over identified (worst joint): {gain:.3g} (target at least {AT_LEAST:g}); '
            f'identified over true: {cost:.3g} (target at most {AT_MOST:g}).'])

    def plot(self, path):
        """
        Write the figure of the three runs: positions, errors and torques.

        Parameters
        ----------
        path : str or pathlib.Path
            The PNG file.

        """
        plots.plot({LABELS[m]: self.runs[m] for m in MODELS}, path,
                   title=f'CTC on {self.case.robot} with the nominal, identified and true model')


def study(case, base, directory, record, progress=lambda text: None):
    """
    Run the loop: excite and record under nominal CTC, identify, track with each model.

    Parameters
    ----------
    case : Case
        The study.
    base : tuple of schema.Params
        The nominal arm's plant, controller and reference parameters, completed
        (`commands.read_all`).
    directory : str or pathlib.Path
        Where the series, the bags (`record`'s) and the identified URDF go.
    record : callable
        record(name, params, duration) -> (simulate.Run, path of its bag): a closed-loop run
        of the plant, controller and reference parameters `params`, recorded as the plant
        publishes its joint_states.
    progress : callable, optional
        Given a line of text at each step.

    Returns
    -------
    Loop
        The figures.

    Raises
    ------
    ValueError
        A bad case (`parameters`); estimate.IdentifyError, from the bags.

    """
    plant, nominal_plant, controllers, ref_p = parameters(case, base)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    names = ('fit', 'check', 'track') if case.held_out else ('fit',)
    files, cutoff = {}, 0.0
    for k, name in enumerate(names):
        files[name] = directory / f'excite_{case.seed + k}.yaml'
        progress(f'designing excitation series {files[name].name} ...')
        top = identification.write_excitation(
            nominal_plant, files[name], case.robot, seed=case.seed + k, period=case.duration,
            harmonics=HARMONICS, iterations=case.iterations).top_frequency
        cutoff = max(cutoff, derivatives.CUTOFF_FACTOR * top)
    files.setdefault('track', files['fit'])
    length = case.duration + case.settle
    recorded = {}
    for name in names[:2]:
        progress(f'CTC with the nominal URDF on {files[name].name}, recorded ...')
        recorded[name] = record(f'loop_{name}', (plant, controllers['nominal'],
                                                 series(ref_p, files[name])),
                                length)
    progress('identifying ...')
    found = identification.identify(nominal_plant, [recorded['fit'][1]],
                                    recorded['check'][1] if 'check' in recorded else None,
                                    cutoff)
    urdf = directory / 'identified.urdf'
    consistent = identification.write_urdf(urdf, nominal_plant, found)
    controllers['identified'] = identified_controller(controllers['nominal'], urdf)
    runs = {} if case.held_out else {'nominal': recorded['fit'][0]}
    for model in MODELS:
        if model not in runs:
            progress(f'CTC with the {LABELS[model]} on {files["track"].name} ...')
            runs[model], _ = record(f'loop_{model}', (plant, controllers[model],
                                                      series(ref_p, files['track'])),
                                    length)
    return Loop(case, list(plant.joints), runs, found, urdf, consistent)


def write(loop, directory):
    """
    Write the study's figures beside its bags: loop.json and tracking.png.

    Parameters
    ----------
    loop : Loop
        The figures.
    directory : str or pathlib.Path
        The study's directory.

    """
    Path(directory, 'loop.json').write_text(json.dumps(loop.to_dict(), indent=1) + '\n',
                                            encoding='utf-8')
    loop.plot(Path(directory) / 'tracking.png')
