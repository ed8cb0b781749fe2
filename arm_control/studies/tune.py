"""
Tune the gains as the source did by trial and error, automated on the batched simulator.

- `sweep_wn` (section 7.2): "we started from wn = 0.1 and increased it until the step response
  of the closed loop is fast enough, and the control torques reach saturation for a small time
  interval". Every candidate wn is simulated in one batch; the first that settles within
  `settle` seconds while saturating for at most `max_saturation` of the run is chosen.
- `sweep_ki` (section 7.3): "we increase the gain starting from 0.1 until the maximum steady
  state error starts to increase. We keep the previous iterated value." An integrator only acts
  on a model error, so the plant's parameters should differ from the controller's (payload,
  friction, masses, another URDF).

On the source's arm the candidates run as one batch; on a URDF arm, whose model takes one state
at a time, one after the other.
"""

from dataclasses import dataclass

import numpy as np

from . import analysis, offline, plots
from ..configure import arms, builders
from ..control import computed_torque, ctc_design, design, independent_joint, saturation
from ..sim import simulate


@dataclass
class Sweep:
    """
    A sweep: the candidate values, their figures by name, and the index chosen.

    Parameters
    ----------
    parameter : str
        The swept parameter's name ('wn', 'Ki').
    values : ndarray, shape (m,)
        The candidate values (wn in rad/s, or Ki).
    figures : dict of str to ndarray
        Each figure's name (with its unit) to its value per candidate, shape (m,).
    chosen : int
        The index of the value chosen.

    """

    parameter: str
    values: np.ndarray
    figures: dict
    chosen: int

    @property
    def value(self):
        """Give the value chosen, values[chosen]."""
        return float(self.values[self.chosen])

    def table(self):
        """
        Format the sweep as a plain-text table: one line per candidate, the chosen one marked.

        Returns
        -------
        str
            The table.

        """
        names = list(self.figures)
        lines = [f'{self.parameter:>8} | ' + ' | '.join(f'{n:>16}' for n in names)]
        lines.append('-' * len(lines[0]))
        for i, v in enumerate(self.values):
            mark = '  <- chosen' if i == self.chosen else ''
            lines.append(f'{v:8.3g} | ' + ' | '.join(
                f'{self.figures[n][i]:16.4g}' for n in names) + mark)
        return '\n'.join(lines)

    def plot(self, path, limits=None):
        """
        Plot the figures against the swept value, the choice marked, bounds dotted.

        Parameters
        ----------
        path : str or path-like
            The PNG file written.
        limits : dict of str to float, optional
            A bound per figure's name, drawn as a dotted line.

        """
        with plots.figure(path, len(self.figures), 1, (8, 2.6 * len(self.figures))) as axes:
            for ax, (name, y) in zip(axes[:, 0], self.figures.items()):
                ax.plot(self.values, y, '.-')
                chosen = f'chosen {self.parameter} = {self.value:.3g}'
                ax.axvline(self.value, color='r', lw=1, label=chosen)
                if limits and name in limits:
                    ax.axhline(limits[name], color='k', ls=':', lw=1, label='bound')
                ax.set_ylabel(name)
                ax.legend(fontsize=8)
            axes[-1, 0].set_xlabel(self.parameter)


def _candidates(plant_p, ctrl_p, law, count, ref, duration):
    """
    Run each of `count` candidates: a Run of arrays (N, count, n).

    law(i) is the law of candidate i (i an index, or a slice of them all for a batch): one batch
    on the closed form, one run after another on a URDF arm.

    """
    rate = plant_p.rate_hz
    if arms.arm_of(plant_p).closed_form and arms.arm_of(ctrl_p).closed_form:
        plant = builders.build_plant(plant_p, np.tile(plant_p.initial_position, (count, 1)),
                                     np.tile(plant_p.initial_velocity, (count, 1)))
        return simulate.simulate(plant, law(slice(None)), ref, duration, rate)
    runs = [simulate.simulate(builders.build_plant(plant_p), law(i), ref, duration, rate)
            for i in range(count)]
    return simulate.Run(t=runs[0].t, tau_max=runs[0].tau_max, **{
        k: np.stack([getattr(r, k) for r in runs], 1) for k in simulate.SERIES})


def sweep_wn(plant_p, ctrl_p, ref_p, values, settle=1.0, max_saturation=0.1, duration=5.0,
             law='pd'):
    """
    Simulate step responses for each wn (every joint), eq. 38 gains; choose as the source did.

    Settling is to within 2 % of the response's own final value (a PD keeps a steady-state
    error, so it never enters a band around the reference); saturation is the largest share of
    steps a joint's torque spends at the limit. The first value that settles within `settle`
    while saturating for at most `max_saturation` is chosen.

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters (the arm simulated, its rate and initial state).
    ctrl_p : schema.Params
        The controller's parameters (its model of the arm, zeta, the joints).
    ref_p : schema.Params
        The reference's parameters: its step is the one responded to.
    values : array_like, shape (m,)
        The candidate wn (rad/s), in the order tried.
    settle : float, optional
        The longest settling time accepted (s).
    max_saturation : float, optional
        The largest share of the run a joint's torque may spend at the limit.
    duration : float, optional
        Length of each run (s).
    law : {'pd', 'pdg'}, optional
        PD (eq. 35) or PD plus gravity compensation (eq. 40).

    Returns
    -------
    Sweep
        The figures 'settling (s)' and 'saturated' per wn, and the wn chosen.

    Raises
    ------
    ValueError
        If `law` is neither, or no wn meets both bounds.

    """
    values = np.asarray(values, float)
    wn = np.repeat(values[:, np.newaxis], len(ctrl_p.joints), axis=1)
    Kp, Kd = design.pd_gains(np.asarray(ctrl_p.pd.zeta), wn, *builders.joint_design(ctrl_p))
    model, gain = builders.controller_model(ctrl_p, builders.build_model(ctrl_p))
    laws = {'pd': lambda i: independent_joint.PD(Kp[i], Kd[i]),
            'pdg': lambda i: independent_joint.PDG(Kp[i], Kd[i], model, gain)}
    if law not in laws:
        raise ValueError(f'tune wn sweeps pd or pdg, not {law!r}')
    run = _candidates(plant_p, ctrl_p, laws[law], len(values),
                      offline.reference_of(ref_p.replace({'kind': 'step'})), duration)
    size = run.q[-1] - run.q[0]
    settling = np.max(analysis.settling_time(run.t, run.q, run.q[-1], size), axis=-1)
    saturated = np.max(saturation.share(run.tau, run.tau_max), axis=-1)
    ok = np.flatnonzero((settling <= settle) & (saturated <= max_saturation))
    if not ok.size:
        raise ValueError(f'no wn in {values[0]:g} .. {values[-1]:g} settles within {settle} s '
                         f'with at most {max_saturation:.0%} of the run saturated')
    return Sweep('wn', values, {'settling (s)': settling, 'saturated': saturated}, int(ok[0]))


def sweep_ki(plant_p, ctrl_p, ref_p, values, duration=30.0, reference='step'):
    """
    Simulate CTC for each Ki (every joint); keep the value before the error first grows.

    The steady-state error is the largest joint's mean |e| over the last 10 % of the run; the
    chosen value is the one before it first grows (`before_increase`).

    Parameters
    ----------
    plant_p : schema.Params
        The plant's parameters: it should differ from the controller's model, the error an
        integrator acts on.
    ctrl_p : schema.Params
        The controller's parameters (its model of the arm, the CTC poles, the antiwindup).
    ref_p : schema.Params
        The reference's parameters.
    values : array_like, shape (m,)
        The candidate Ki, in the order tried; each must keep the loop stable.
    duration : float, optional
        Length of each run (s).
    reference : str, optional
        The kind of reference followed: step, sine, waypoints or trajectory.

    Returns
    -------
    Sweep
        The figure 'steady-state |e| (rad)' per Ki, and the Ki chosen.

    Raises
    ------
    design.UnstableDesign
        If a candidate Ki makes the loop unstable (`design.check_stable`).

    """
    values = np.asarray(values, float)
    K = ctc_design.ctc_state_feedback(ctrl_p.ctc.poles)
    Ki = np.repeat(values[:, np.newaxis], len(ctrl_p.joints), axis=1)
    for v in values:
        design.check_stable(ctc_design.ctc_poles(K, v), f'CTC with Ki = {v:g}')
    model, gain = builders.controller_model(ctrl_p, builders.build_model(ctrl_p))
    run = _candidates(plant_p, ctrl_p, lambda i: computed_torque.CTC(
        model, K, Ki[i], builders.command_limit(ctrl_p), ctrl_p.antiwindup, gain),
        len(values), offline.reference_of(ref_p.replace({'kind': reference})), duration)
    error = np.max(analysis.residual(run.e)[0], axis=-1)
    return Sweep('Ki', values, {'steady-state |e| (rad)': error}, before_increase(error))


def before_increase(error, rtol=0.01, floor=1e-9):
    """
    Find the index before the first step at which `error` grows by more than rtol and floor.

    Growth within rounding noise is not growth.

    Parameters
    ----------
    error : array_like, shape (m,)
        The error per candidate, in the order tried.
    rtol : float, optional
        The relative growth that counts.
    floor : float, optional
        The absolute growth that counts, added to rtol's (in the error's unit).

    Returns
    -------
    int
        The index before the first growth; the last index if it never grows.

    Examples
    --------
    >>> before_increase([0.3, 0.2, 0.1, 0.1, 0.2])
    3

    """
    error = np.asarray(error, float)
    grows = np.flatnonzero(error[1:] > error[:-1] * (1 + rtol) + floor)
    return int(grows[0]) if grows.size else len(error) - 1
