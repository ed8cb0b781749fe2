"""
Write what the `arm-control` commands give a reader: the demo's report.md, the Markdown tables.

The tables are the demo's, `effects`' and `switch`'.
"""

from . import analysis, scenarios


def markdown_table(heads, rows):
    """
    Format a Markdown table of the headings and rows (a `|` in a heading escaped).

    Parameters
    ----------
    heads : sequence of str
        The column headings.
    rows : iterable of sequence
        The rows, each cell written by `str`.

    Returns
    -------
    str
        The table.

    Examples
    --------
    >>> print(markdown_table(['law', 'RMS e (rad)'], [['pd', 0.1], ['ctc', 0.002]]))
    | law | RMS e (rad) |
    | --- | --- |
    | pd | 0.1 |
    | ctc | 0.002 |

    """
    lines = ['| ' + ' | '.join(h.replace('|', '\\|') for h in heads) + ' |',
             '|' + ' --- |' * len(heads)]
    return '\n'.join(lines + ['| ' + ' | '.join(map(str, row)) + ' |' for row in rows])


def metrics_markdown(results):
    """
    Format the metrics of each run as a Markdown table, a row per run and joint.

    Parameters
    ----------
    results : dict of str to dict
        A run's name to its `analysis.metrics`.

    Returns
    -------
    str
        The table, one column per metric of `analysis.METRICS`.

    """
    keys = list(analysis.METRICS)
    heads = ['run', 'joint'] + [f'{h} ({u})' for h, u in analysis.METRICS.values()]
    return markdown_table(heads, [[name, f'q{j + 1}', *(analysis.fmt(m[k][j]) for k in keys)]
                                  for name, m in results.items()
                                  for j in range(len(m[keys[0]]))])


def largest_gap(results, offline):
    """
    Find the largest difference in max |e| or RMS e between two sets of metrics of the same runs.

    Parameters
    ----------
    results : dict of str to dict
        A run's name to its `analysis.metrics`.
    offline : dict of str to dict
        The same runs' metrics from another source (the offline simulation), by name.

    Returns
    -------
    float
        The largest difference over runs, joints and the two metrics (rad).

    """
    return max(abs(a - b) for name in results for key in ('max_abs_error', 'rms_error')
               for a, b in zip(results[name][key], offline[name][key]))


def demo(name, realtime, results, gap, joints, loop):
    """
    Write the demo's report.md: the source's section 7 over ROS, the 6-DOF arm's, the loop.

    It holds their metrics, the gap from the offline runs, the identified loop's errors and
    ratios, and the plots the demo writes beside it.

    Parameters
    ----------
    name : str
        The demo's output directory, named in the title and the commands shown.
    realtime : bool
        Whether the runs were realtime (else lockstep).
    results : dict of str to dict
        Each run's `analysis.metrics` by scenario name: SECTION_7's and SIX_DOF's.
    gap : float
        The largest difference from the offline runs (`largest_gap`, rad).
    joints : sequence of str
        The 6-DOF arm's joint names.
    loop : identify_loop.Loop
        The loop closed on an identified arm (its figure: loop_tracking.png).

    Returns
    -------
    str
        The report, Markdown.

    """
    six = [s.name for s in scenarios.SIX_DOF]
    source = {k: v for k, v in results.items() if k not in six}
    arm6 = {k: results[k] for k in six}
    pdg, ctc = (max(results[k]['max_abs_error']) for k in ('pdg_sine', 'ctc_sine'))
    report = [f'# arm_control demo, {name}', '',
              f'{"Realtime" if realtime else "Lockstep"} runs over ROS, one bag each '
              f'in this directory (`arm-control analyze {name}/<run>`).', '',
              metrics_markdown(source), '',
              f'Largest difference in max |e| or RMS e from `arm-control simulate` of the same '
              f'scenarios: {gap:.3g} rad (the 6-DOF arm\'s below included).', '']
    for s in scenarios.SECTION_7:
        report += [f'## {s.name} ({s.figures})', '', f'![{s.name}]({s.name}.png)', '']
    report += ['## PD+G against CTC (section 7.3)', '',
               f'Sine tracking after 2 s: max |e| {pdg:.4f} rad with PD+G, {ctc:.2e} rad with '
               f'CTC, {pdg / ctc:.0f} times smaller (the source: about 0.05 against 0.01 rad).',
               '', '![PD+G against CTC](pdg_vs_ctc.png)', '']
    ratio = [a / b for a, b in zip(*(arm6[k]['max_abs_error'] for k in six))]
    report += ['## The 6-DOF arm (ur5_like): PD+G against CTC', '',
               f'From home through three poses and back (`{scenarios.SIX_DOF[0].trajectory}`, '
               f'2 s a quintic move), {scenarios.SIX_DOF[0].duration:g} s; q1 to q6 are '
               f'{", ".join(joints)}.', '', metrics_markdown(arm6), '',
               f'CTC\'s max |e| is {min(ratio):.0f} to {max(ratio):.0f} times smaller than '
               f'PD+G\'s, joint by joint.', '']
    for name in six:
        report += [f'### {name}', '', f'![{name}]({name}.png)', '']
    report += ['![PD+G against CTC on ur5_like](ur5_like_pdg_vs_ctc.png)', '']
    report += ['## CTC with an identified model', '', loop.markdown(), '',
               'These runs are in lockstep whatever the others were (identification wants '
               'evenly spaced states).', '', '![the three models](loop_tracking.png)', '']
    return '\n'.join(report)


def effects(rows, duration, last, ros):
    """
    Format the table of `arm-control effects`, figures over the `last` share of the run.

    Parameters
    ----------
    rows : iterable of tuple
        (effect, law, steady-state |e| per joint, oscillation per joint) offline, followed by
        the same two over ROS if `ros` (rad, `analysis.residual`).
    duration : float
        Length of the runs (s).
    last : float
        The share of each run, at its end, the figures are over.
    ros : bool
        Whether the rows hold the runs over ROS too.

    Returns
    -------
    str
        The header line and the Markdown table.

    """
    heads = ['effect', 'law', 'steady-state |e| q1, q2 (rad)', 'oscillation q1, q2 (rad)']
    if ros:
        heads += ['over ROS: steady-state', 'over ROS: oscillation']
    return (f'step from rest to q_d = ({scenarios.UPRIGHT[0]:.4f}, 0) rad, {duration:g} s; '
            f'figures over the last {last:.0%}\n\n' + markdown_table(heads, [
                [effect, law, *(', '.join(f'{x:.2g}' for x in pair) for pair in pairs)]
                for effect, law, *pairs in rows]))


def switch(rows, at, after):
    """
    Format the table of `arm-control switch`.

    Parameters
    ----------
    rows : list of dict
        The rows of `switching.compare`.
    at : float
        Time of the switch (s).
    after : float
        Time run after the switch (s).

    Returns
    -------
    str
        The header line and the Markdown table.

    """
    return (f'q_d = sine (reference parameters), switched at {at:g} s; errors over the '
            f'{after:g} s after, "late": their last quarter\n\n' + markdown_table(
                ['from', 'to', 'bumpless', 'jump (N m)', 'max |e| (rad)', 'RMS e (rad)',
                 'late max |e| (rad)'],
                [[r['old'], r['new'], 'yes' if r['bumpless'] else 'no', f'{r["jump"]:.2g}',
                  f'{r["max_abs_error"]:.3g}', f'{r["rms_error"]:.3g}',
                  f'{r["late_max_abs_error"]:.2g}'] for r in rows]))
