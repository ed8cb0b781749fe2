"""
What the plant and the controller report on /diagnostics, and at which level.

ros2_control's nodes publish diagnostic_msgs/DiagnosticArray on /diagnostics about once a second
(diagnostic_updater); the nodes do the same every `diagnostics.period` seconds of steady time, so
that a report comes in lockstep under sim time too. A report judges the window since the one before
it. A node keeps counts from its start (steps, commands, refused states, ...),
`diagnostic_windows.Window` turns them into what they grew by in the window, and each check holds a
figure of the window (a share of its events, a count, a time) against two thresholds, the
parameters `diagnostics.<check>.warn` and `diagnostics.<check>.error`: a figure above `warn` is
WARN, above `error` ERROR. A figure at a threshold is not above it, so a threshold of 0 makes a
single event count; a warn above error leaves only ERROR. A status has the level of its worst
check; a few states have a level of their own: a plant that waits for its controller, or a
controller that waits for states, is WARN; a diverged plant, a lockstep loop that stands still and
a failed law are ERROR.

No rclpy here: the nodes fill a DiagnosticArray from a `Status`.
"""

import collections
from typing import NamedTuple

import numpy as np

from ..configure import builders

OK, WARN, ERROR = 0, 1, 2           # the levels of diagnostic_msgs/DiagnosticStatus


def level(value, warn, error):
    """
    Judge a figure against its thresholds: above error ERROR, above warn WARN, else OK.

    Parameters
    ----------
    value : float
        The figure (a share, a count, a time in s).
    warn : float
        The WARN threshold, in the figure's unit.
    error : float
        The ERROR threshold, in the figure's unit.

    Returns
    -------
    int
        OK, WARN or ERROR (0, 1, 2).

    Examples
    --------
    A figure at a threshold is not above it:

    >>> level(0.1, warn=0.1, error=0.5), level(0.2, 0.1, 0.5), level(0.6, 0.1, 0.5)
    (0, 1, 2)

    """
    return ERROR if value > error else WARN if value > warn else OK


class Status(NamedTuple):
    """
    One DiagnosticStatus.

    Parameters
    ----------
    level : int
        OK, WARN or ERROR.
    message : str
        What is wrong, or 'OK'.
    values : list of tuple of str
        The (key, value) texts.

    """

    level: int
    message: str
    values: list


def _share(value):
    return f'{100 * value:.3g} %'


def _ms(value):
    return f'{1e3 * value:.3g} ms'


def _ratio(part, whole):
    return part / whole if whole else 0.0


def _status(p, checks, values, states=()):
    """
    Build a Status from checks and states of the node's own.

    Checks are (parameter group, figure, what it is, its format), states (level, message); the
    message names each figure above a threshold, or says OK.
    """
    worst, said = OK, []
    for lv, text in states:
        worst = max(worst, lv)
        said.append(text)
    for name, value, what, show in checks:
        levels = getattr(p.diagnostics, name)
        warn, error = levels.warn, levels.error
        lv = level(value, warn, error)
        if lv:
            worst = max(worst, lv)
            said.append(f'{what} {show(value)} > {show(error if lv == ERROR else warn)}')
    return Status(worst, '; '.join(said) or 'OK', values)


def _count(grown, totals, name):
    return f'{grown[name]} ({totals[name]} since start)'


def plant(p, seconds, grown, totals, started, diverged, alone=False):
    """
    Judge the plant over a window.

    Parameters
    ----------
    p : dict
        The plant node's parameters (mode, rate_hz, lockstep_timeout, lockstep_listeners and
        the diagnostics.* thresholds).
    seconds : float
        The window's length (s).
    grown : collections.Counter
        Counts in the window: 'steps', 'published' states, 'commands' received and 'refused',
        lockstep 'misses' (steps under zero torque after the opt-in lockstep_timeout), 'late
        commands' (dropped) and 'states sent again', and in realtime 'late ticks' (a tick
        that took the steps of periods it missed), 'missed periods' and 'zero torque steps'
        (after command_timeout).
    totals : dict of str to int
        The same counts since start.
    started : bool
        Stepping (lockstep) or commanded (realtime).
    diverged : bool
        Holding its last finite state.
    alone : bool, optional
        Lockstep: started, and no controller publishes commands now (it waits for one).

    Returns
    -------
    Status
        The plant's status.

    """
    totals, lockstep, steps = collections.Counter(totals), p.mode == 'lockstep', grown['steps']
    values = [('mode', p.mode), ('rate set (Hz)', f'{p.rate_hz:g}'),
              ('rate achieved (Hz)', f'{grown["published"] / seconds:.1f}'),
              ('real-time factor', f'{steps / seconds / p.rate_hz:.3g}'),
              ('steps', _count(grown, totals, 'steps'))]
    if lockstep:
        uncommanded, states = grown['misses'], []
        values += [('lockstep misses', _count(grown, totals, 'misses')),
                   ('late commands dropped', _count(grown, totals, 'late commands')),
                   ('states sent again', _count(grown, totals, 'states sent again'))]
        if alone:
            states = [(WARN, 'waiting for a controller: none publishes commands')]
        elif started and not steps:
            states = [(ERROR, f'no step in {seconds:.2f} s: waiting for a command' + (
                f' (lockstep_timeout {p.lockstep_timeout:g} s)' if p.lockstep_timeout else
                ''))]
        waiting = (f'waiting for {p.lockstep_listeners} joint_states subscriber(s) and a '
                   f'command publisher')
    else:
        uncommanded, states = grown['zero torque steps'], []
        values += [(k, _count(grown, totals, k)) for k in ('late ticks', 'missed periods')]
        values.append(('steps under zero torque (command_timeout)',
                       _count(grown, totals, 'zero torque steps')))
        waiting = 'holding the arm until the first command'
    values += [('commands received', _count(grown, totals, 'commands')),
               ('commands refused', _count(grown, totals, 'refused')),
               ('window (s)', f'{seconds:.3f}')]
    if diverged:
        return Status(ERROR, 'integration diverged: holding the last finite state; call ~/reset',
                      values)
    if not started:
        return Status(WARN, waiting, values)
    checks = [('missed_commands', _ratio(uncommanded, steps), 'steps without a command', _share),
              ('refused_commands', _ratio(grown['refused'], grown['commands']),
               'refused commands', _share)]
    if not lockstep:
        checks.insert(0, ('missed_periods', _ratio(grown['missed periods'], steps),
                          'periods missed', _share))
    return _status(p, checks, values, states)


def controller(p, seconds, grown, totals, update, age, since, integrator):
    """
    Judge the controller over a window.

    Parameters
    ----------
    p : dict
        The controller node's parameters (type, antiwindup, the command limit's and the
        diagnostics.* thresholds).
    seconds : float
        The window's length (s).
    grown : collections.Counter
        `tracking.Tracker.counts` in the window ('states' answered, 'saturated' commands,
        'refused state', 'skipped' (behind a newer one), 'duplicate', 'sent again', 'refused
        trajectory', 'accepted trajectory', 'repeated trajectory', 'law failed', ...) and,
        with an integrator, its 'frozen' updates.
    totals : dict of str to int
        The same counts since start.
    update : tuple
        `diagnostic_windows.Durations.take()` of the time the tracker took per state (s).
    age : tuple
        `diagnostic_windows.Durations.take()` of the states' age when handled (s).
    since : float or None
        The time since the last state answered (s), None before the first.
    integrator : bool
        The law has an integrator (pid, ctc).

    Returns
    -------
    Status
        The controller's status.

    """
    totals, states = collections.Counter(totals), grown['states']
    update_n, update_mean, update_max = update
    age_n, age_mean, age_max = age
    law = p.type + (f', {p.antiwindup}' if integrator else '')
    limit = ', '.join(f'{v:g}' for v in np.ravel(builders.command_limit(p)))
    values = [('law', law), ('command limit', limit),
              ('states answered', _count(grown, totals, 'states')),
              ('rate (Hz)', f'{states / seconds:.1f}'),
              ('update time mean, max (us)', '-' if not update_n else
               f'{1e6 * update_mean:.1f}, {1e6 * update_max:.1f}'),
              ('saturated commands', _share(_ratio(grown['saturated'], states))),
              ('frozen integrators', _share(_ratio(grown['frozen'], states)) if integrator
               else '-'),
              ('refused states (malformed)', _count(grown, totals, 'refused state')),
              ('states skipped (a newer one had come)', _count(grown, totals, 'skipped')),
              ('refused trajectories', _count(grown, totals, 'refused trajectory')),
              ('accepted trajectories', _count(grown, totals, 'accepted trajectory')),
              ('repeated trajectories (ignored)', _count(grown, totals, 'repeated trajectory')),
              ('state age mean, max (ms)', '-' if not age_n else
               f'{1e3 * age_mean:.3f}, {1e3 * age_max:.3f}'),
              ('time since the last state (ms)', '-' if since is None else f'{1e3 * since:.1f}')]
    values += [(f'{k}s', _count(grown, totals, k)) for k in
               ('duplicate', 'outlier', 'restart', 'jump')]
    values += [('states sent again, answered again', _count(grown, totals, 'sent again')),
               ('law failures', _count(grown, totals, 'law failed')),
               ('window (s)', f'{seconds:.3f}')]
    if since is None:
        return Status(WARN, 'waiting for joint_states', values)
    received = states + grown['refused state'] + grown['duplicate'] + grown['skipped']
    checks = [('update_time', update_mean or 0.0, 'mean update time', _ms),
              ('saturation', _ratio(grown['saturated'], states), 'saturated commands', _share),
              ('refused_states', _ratio(grown['refused state'] + grown['duplicate'], received),
               'refused joint_states', _share),
              ('refused_trajectories', grown['refused trajectory'], 'refused trajectories', str),
              ('state_age', age_mean or 0.0, 'mean state age', _ms),
              ('state_age', since, 'time since the last state', _ms)]
    if integrator:
        checks.insert(2, ('frozen_integrators', _ratio(grown['frozen'], states),
                          'updates with a frozen integrator', _share))
    failed = grown['law failed']
    return _status(p, checks, values, [(ERROR, f'the law failed {failed} times: zero torque')]
                   if failed else [])
