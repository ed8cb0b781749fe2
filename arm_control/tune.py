"""
The source's trial-and-error tuning, automated on the batched simulator.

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

from . import analysis, config, control_laws, design, offline, saturation, simulate


@dataclass
class Sweep:
    """A sweep: the candidate values, their figures by name, and the index chosen."""

    parameter: str
    values: np.ndarray
    figures: dict
    chosen: int

    @property
    def value(self):
        return float(self.values[self.chosen])

    def table(self):
        names = list(self.figures)
        lines = [f'{self.parameter:>8} | ' + ' | '.join(f'{n:>16}' for n in names)]
        lines.append('-' * len(lines[0]))
        for i, v in enumerate(self.values):
            mark = '  <- chosen' if i == self.chosen else ''
            lines.append(f'{v:8.3g} | ' + ' | '.join(
                f'{self.figures[n][i]:16.4g}' for n in names) + mark)
        return '\n'.join(lines)

    def plot(self, path, limits=None):
        """The figures against the swept value, the choice marked, bounds dotted."""
        with analysis.figure(path, len(self.figures), 1, (8, 2.6 * len(self.figures))) as axes:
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
    The run of each of `count` candidates, law(i) the law of candidate i (i an index, or a
    slice of them all for a batch): one batch on the closed form, one run after another on a
    URDF arm. A Run of arrays (N, count, n).
    """
    rate = plant_p['rate_hz']
    if config.arm_of(plant_p).closed_form and config.arm_of(ctrl_p).closed_form:
        plant = config.build_plant(plant_p, np.tile(plant_p['initial_position'], (count, 1)),
                                   np.tile(plant_p['initial_velocity'], (count, 1)))
        return simulate.simulate(plant, law(slice(None)), ref, duration, rate)
    runs = [simulate.simulate(config.build_plant(plant_p), law(i), ref, duration, rate)
            for i in range(count)]
    return simulate.Run(t=runs[0].t, tau_max=runs[0].tau_max, **{
        k: np.stack([getattr(r, k) for r in runs], 1) for k in simulate.SERIES})


def sweep_wn(plant_p, ctrl_p, ref_p, values, settle=1.0, max_saturation=0.1, duration=5.0,
             law='pd'):
    """
    Step responses for each wn (every joint), eq. 38 gains; choose as the source did.

    Settling is to within 2 % of the response's own final value (a PD keeps a steady-state
    error, so it never enters a band around the reference); saturation is the largest share of
    steps a joint's torque spends at the limit.
    """
    values = np.asarray(values, float)
    wn = np.repeat(values[:, np.newaxis], len(ctrl_p['joints']), axis=1)
    Kp, Kd = design.pd_gains(np.asarray(ctrl_p['pd.zeta']), wn, *config.joint_design(ctrl_p))
    model, gain = config.controller_model(ctrl_p, config.build_model(ctrl_p))
    laws = {'pd': lambda i: control_laws.PD(Kp[i], Kd[i]),
            'pdg': lambda i: control_laws.PDG(Kp[i], Kd[i], model, gain)}
    if law not in laws:
        raise ValueError(f'tune wn sweeps pd or pdg, not {law!r}')
    run = _candidates(plant_p, ctrl_p, laws[law], len(values),
                      offline.reference_of({**ref_p, 'kind': 'step'}), duration)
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
    CTC runs for each Ki (every joint); the steady-state error is the largest joint's mean |e|
    over the last 10 % of the run. The chosen value is the one before the error first grows
    (`before_increase`).
    """
    values = np.asarray(values, float)
    K = design.ctc_state_feedback(ctrl_p['ctc.poles'])
    Ki = np.repeat(values[:, np.newaxis], len(ctrl_p['joints']), axis=1)
    for v in values:
        design.check_stable(design.ctc_poles(K, v), f'CTC with Ki = {v:g}')
    model, gain = config.controller_model(ctrl_p, config.build_model(ctrl_p))
    run = _candidates(plant_p, ctrl_p, lambda i: control_laws.CTC(
        model, K, Ki[i], config.command_limit(ctrl_p), ctrl_p['antiwindup'], gain),
        len(values), offline.reference_of({**ref_p, 'kind': reference}), duration)
    error = np.max(analysis.residual(run.e)[0], axis=-1)
    return Sweep('Ki', values, {'steady-state |e| (rad)': error}, before_increase(error))


def before_increase(error, rtol=0.01, floor=1e-9):
    """
    The index before the first step at which `error` grows by more than rtol and floor (growth
    within rounding noise is not growth); the last index if it never grows.
    """
    error = np.asarray(error, float)
    grows = np.flatnonzero(error[1:] > error[:-1] * (1 + rtol) + floor)
    return int(grows[0]) if grows.size else len(error) - 1
