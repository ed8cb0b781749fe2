"""
What a robustness study draws: the plant's uncertain parameters, from a YAML file, and a seed.

The file (docs/robustness-study.md) maps each uncertain quantity to a distribution; every key is
optional and an unknown one is refused, naming it. A distribution is a number (fixed), or
``{uniform: [low, high]}``, or ``{normal: [mean, std]}``; a per-joint key takes one for every
joint or a list of one per joint. ``constraints`` sets the action's tolerances
(`constraints.*` of the controller) the scenarios are scored on.

Each quantity is a plant parameter the controller's model does not see: set, a factor on the
arm's own value, or an offset from it (`QUANTITIES`). A uniform range outside the parameter's
declared range (a negative mass scale or noise) is refused naming the key; normal draws are
clipped to that range. The draws are made in the order of `QUANTITIES` whatever the file's
order, from one generator seeded with the seed: the same file and seed give the same scenarios.
"""

from dataclasses import dataclass

import numpy as np
import yaml

from ..messages.ros_yaml import Loader
from ..params import declarations
from ..params.schema import ConfigError

MAX_SAMPLES = 100_000       # scenarios a study may ask for


@dataclass(frozen=True)
class Quantity:
    """
    An uncertain quantity of the file and the plant parameter it draws.

    Parameters
    ----------
    parameter : str
        The plant's parameter (dotted name).
    per_joint : bool
        One value per joint, else one per scenario.
    how : {'set', 'factor', 'offset'}
        The draw is the value, a factor on the arm's value, or added to it.
    unit : str
        The draw's unit, for the docs and the report.

    """

    parameter: str
    per_joint: bool
    how: str
    unit: str


QUANTITIES = {
    'mass_scale': Quantity('arm.mass_scale', False, 'set', ''),
    'payload': Quantity('arm.payload', False, 'set', 'kg'),
    'viscous': Quantity('arm.b', True, 'factor', 'x'),
    'coulomb': Quantity('arm.fc', True, 'set', 'N m'),
    'deadzone': Quantity('deadzone', True, 'set', 'N m'),
    'backlash': Quantity('backlash.gap', True, 'set', 'rad'),
    'resolution': Quantity('sensor.resolution', False, 'set', 'rad'),
    'position_noise': Quantity('sensor.position_noise', False, 'set', 'rad'),
    'velocity_noise': Quantity('sensor.velocity_noise', False, 'set', 'rad/s'),
    'initial_position': Quantity('initial_position', True, 'offset', 'rad'),
    'initial_velocity': Quantity('initial_velocity', True, 'offset', 'rad/s'),
}
CONSTRAINTS = ('trajectory', 'goal', 'stopped_velocity_tolerance', 'goal_time')
_DECLARED = {p.name: p for p in declarations.PLANT}
_NOISE = ('resolution', 'position_noise', 'velocity_noise')


def _bounds(key):
    """Give the range (low, high) a draw of `key` must stay in."""
    q = QUANTITIES[key]
    if q.how == 'factor':
        return 0.0, np.inf
    if q.how == 'offset':
        return -np.inf, np.inf
    p = _DECLARED[q.parameter]
    low = -np.inf if p.low is None else p.low if p.off is None else min(p.low, p.off)
    return low, (np.inf if p.high is None else p.high)


def _distribution(key, spec, name=None):
    """
    Check one distribution of `key` (named `name` in errors).

    A number v is ('uniform', v, v); else ('uniform', low, high) or ('normal', mean, std).
    """
    low, high = _bounds(key)
    key = name or key
    if isinstance(spec, bool) or not isinstance(spec, (int, float, dict)):
        raise ConfigError(f'{key}: a distribution is a number, {{uniform: [low, high]}} or '
                          f'{{normal: [mean, std]}}, got {spec!r}')
    if not isinstance(spec, dict):
        spec = {'uniform': [spec, spec]}
    if len(spec) != 1 or next(iter(spec)) not in ('uniform', 'normal'):
        raise ConfigError(f'{key}: a distribution is {{uniform: [low, high]}} or '
                          f'{{normal: [mean, std]}}, got {spec!r}')
    (kind, args), = spec.items()
    if (not isinstance(args, list) or len(args) != 2
            or not all(isinstance(a, (int, float)) and not isinstance(a, bool)
                       and np.isfinite(a) for a in args)):
        raise ConfigError(f'{key}: {kind} takes two finite numbers, got {args!r}')
    a, b = float(args[0]), float(args[1])
    if kind == 'uniform' and not (low <= a <= b <= high):
        raise ConfigError(f'{key}: uniform [{a:g}, {b:g}] is not a range within '
                          f'[{low:g}, {high:g}] (low <= high, within what the parameter takes)')
    if kind == 'normal' and not (b >= 0 and low <= a <= high):
        raise ConfigError(f'{key}: normal [{a:g}, {b:g}] needs std >= 0 and a mean within '
                          f'[{low:g}, {high:g}]')
    return kind, a, b


@dataclass(frozen=True)
class Study:
    """
    The uncertain quantities of a study, checked.

    Parameters
    ----------
    distributions : dict
        {key of QUANTITIES: a tuple of (kind, a, b), one per joint of a per-joint key}.
    constraints : dict
        {name in CONSTRAINTS: value}, as the file gives them.

    """

    distributions: dict
    constraints: dict

    @classmethod
    def read(cls, path, n):
        """
        Read and check a distribution file for an arm of n joints.

        Parameters
        ----------
        path : str or None
            The YAML file; None: no uncertainty (the nominal plant only).
        n : int
            The arm's joint count.

        Returns
        -------
        Study
            The study.

        Raises
        ------
        ConfigError
            An unreadable file, an unknown key or a bad distribution, naming the key.

        """
        if path is None:
            return cls({}, {})
        try:
            with open(path, encoding='utf-8') as f:
                doc = yaml.load(f, Loader=Loader)
        except OSError as err:
            raise ConfigError(f'{path}: cannot read the distribution file ({err.strerror})') \
                from None
        except yaml.YAMLError as err:
            raise ConfigError(f'{path}: not YAML ({str(err).splitlines()[0]})') from None
        return cls.parse({} if doc is None else doc, n, str(path))

    @classmethod
    def parse(cls, doc, n, source='the distributions'):
        """
        Check a distribution document (the YAML file's content).

        Parameters
        ----------
        doc : dict
            {key: distribution} and optionally 'constraints'.
        n : int
            The arm's joint count.
        source : str, optional
            How the document is named in errors.

        Returns
        -------
        Study
            The study.

        Raises
        ------
        ConfigError
            An unknown key or a bad distribution, naming the key.

        """
        if not isinstance(doc, dict):
            raise ConfigError(f'{source}: a mapping of keys to distributions, got {doc!r}')
        unknown = sorted(set(doc) - set(QUANTITIES) - {'constraints'})
        if unknown:
            raise ConfigError(f'{unknown[0]}: not a key of the distribution file (keys: '
                              f'{", ".join(QUANTITIES)}, constraints)')
        distributions = {}
        for key in QUANTITIES:
            if key not in doc:
                continue
            spec = doc[key]
            if QUANTITIES[key].per_joint:
                specs = spec if isinstance(spec, list) else [spec] * n
                if len(specs) != n:
                    raise ConfigError(f'{key}: one distribution, or one per joint ({n}), got '
                                      f'{len(specs)}')
                distributions[key] = tuple(_distribution(key, s, f'{key}[{j}]')
                                           for j, s in enumerate(specs))
            else:
                distributions[key] = (_distribution(key, spec),)
        constraints = doc.get('constraints') or {}
        if not isinstance(constraints, dict) or set(constraints) - set(CONSTRAINTS):
            extra = sorted(set(constraints) - set(CONSTRAINTS)) if isinstance(
                constraints, dict) else [constraints]
            raise ConfigError(f'constraints.{extra[0]}: not a tolerance (constraints takes '
                              f'{", ".join(CONSTRAINTS)})')
        return cls(distributions, dict(constraints))

    def controller_changes(self, n):
        """
        Give the controller's `constraints.*` the file sets, per joint where they are.

        Parameters
        ----------
        n : int
            The arm's joint count.

        Returns
        -------
        dict
            {dotted name: value}, to be validated as the controller's parameters.

        """
        def number(x):      # the file's 1 is the parameter's 1.0; anything else is checked
            return float(x) if isinstance(x, int) and not isinstance(x, bool) else x
        per_joint, out = ('trajectory', 'goal'), {}
        for k, v in self.constraints.items():
            v = [number(x) for x in v] if isinstance(v, list) else number(v)
            out[f'constraints.{k}'] = [v] * n if k in per_joint and not isinstance(v, list) else v
        return out

    def sample(self, plant_p, count, seed):
        """
        Draw `count` scenarios of the plant.

        Parameters
        ----------
        plant_p : schema.Params
            The nominal plant's parameters (the arm's values factors and offsets apply to).
        count : int
            Scenario count, 1 to MAX_SAMPLES.
        seed : int
            The generator's seed.

        Returns
        -------
        Draws
            The drawn values and each scenario's plant parameters.

        Raises
        ------
        ConfigError
            A count out of range, naming --samples.

        """
        if not 1 <= count <= MAX_SAMPLES:
            raise ConfigError(f'--samples: {count} is not within 1 to {MAX_SAMPLES}')
        rng = np.random.default_rng(seed)
        n = len(plant_p.joints)
        columns, changes = {}, {}
        for key, specs in self.distributions.items():
            low, high = _bounds(key)
            draws = np.empty((count, len(specs)))
            for j, (kind, a, b) in enumerate(specs):
                draws[:, j] = (rng.uniform(a, b, count) if kind == 'uniform' else
                               np.clip(rng.normal(a, b, count), low, high))
            q = QUANTITIES[key]
            nominal = np.asarray(plant_p.to_dict()[q.parameter], float)
            value = (draws if q.how == 'set' else draws * nominal if q.how == 'factor'
                     else draws + nominal)
            changes[q.parameter] = value if q.per_joint else value[:, 0]
            names = [f'{key}[{j}]' for j in range(n)] if q.per_joint else [key]
            columns.update({name: draws[:, j] for j, name in enumerate(names)})
        if any(k in self.distributions for k in _NOISE):
            changes['sensor.seed'] = rng.integers(0, 2 ** 31 - 1, count)
        return Draws(columns, changes, count)


@dataclass(frozen=True)
class Draws:
    """
    The scenarios drawn: their values, and the plant parameters they change.

    Parameters
    ----------
    columns : dict
        {'key' or 'key[j]': ndarray, shape (count,)}: each uncertain component as drawn (a
        factor or an offset where the quantity is one).
    changes : dict
        {plant parameter: ndarray, shape (count,) or (count, n)}: the values set.
    count : int
        Scenario count.

    """

    columns: dict
    changes: dict
    count: int

    def of(self, i):
        """
        Give scenario i's plant parameter changes, as a params file gives them.

        Parameters
        ----------
        i : int
            The scenario.

        Returns
        -------
        dict
            {dotted name: float, int or list of float}.

        """
        return {k: v[i].tolist() for k, v in self.changes.items()}
