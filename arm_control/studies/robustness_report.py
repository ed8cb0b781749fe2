"""
Write a robustness study (`robustness.summary`) as a report: markdown, two figures, JSON.

report.md (the pass rate, the metrics, the worst scenarios with their command lines, the
sensitivity table), max_error.png (the distribution of max |e|, passed and failed apart),
sensitivity.png (the KS distance of each component) and report.json, the summary itself.
Nothing in them depends on the time or the machine: the same study gives the same files.
"""

import json
from pathlib import Path

import numpy as np

from . import plots

_METRICS = {'max_abs_error': ('max abs error', 'rad'), 'saturation': ('saturation share', ''),
            'goal_after': ('goal met after the end', 's')}


def markdown(result):
    """
    Give the study as markdown.

    Parameters
    ----------
    result : dict
        `robustness.summary`'s result.

    Returns
    -------
    str
        The report's text.

    """
    low, high = result['pass_rate_ci95']
    lines = [f"# Robustness: {result['controller']} on {result['robot']}", '',
             f"{result['samples']} scenarios (seed {result['seed']}), reference "
             f"{result['reference']}, {result['duration']:g} s at {result['rate_hz']:g} Hz, "
             f"distributions: {result['distributions'] or 'none'}.", '',
             f"**Pass rate {result['pass_rate']:.1%}** ({result['passed']} of "
             f"{result['samples']}; 95 % Wilson interval {low:.1%} to {high:.1%}). Failures: "
             + ', '.join(f'{k} {v}' for k, v in result['failures'].items()) + '.', '',
             f"Tolerances (the action's constraints): {result['tolerances']}.", '',
             '## Metrics', '', '| metric | p5 | p50 | p95 | mean | max |',
             '|---|---|---|---|---|---|']
    for key, (label, unit) in _METRICS.items():
        s = result['metrics'][key]
        cells = ['-'] * 5 if s is None else [f'{s[k]:.4g}'
                                             for k in ('p5', 'p50', 'p95', 'mean', 'max')]
        lines.append(f"| {label}{f' ({unit})' if unit else ''} | " + ' | '.join(cells) + ' |')
    lines += ['', '![max |e|](max_error.png)', '', '## Worst scenarios', '']
    for w in result['worst']:
        e = '-' if w['max_abs_error'] is None else f"{w['max_abs_error']:.4g} rad"
        lines += [f"- scenario {w['index']}: {w['failure'] or 'passed'}, max |e| {e}, "
                  f"saturation {w['saturation']:.3g}", '', '  ```', f"  {w['command']}",
                  '  ```']
    lines += ['', '## Sensitivity of the failures', '',
              'Kolmogorov-Smirnov distance between each component among the failed and among '
              'the passed scenarios (0: no dependence, 1: it separates them).', '',
              '| component | KS distance | failures at |', '|---|---|---|']
    for s in result['sensitivity']:
        d = '-' if s['ks_distance'] is None else f"{s['ks_distance']:.3f}"
        lines.append(f"| {s['component']} | {d} | {s['failures_lean'] or '-'} values |")
    lines += ['', '![sensitivity](sensitivity.png)', '']
    return '\n'.join(lines)


def write(result, scores, out):
    """
    Write report.md, report.json, max_error.png and sensitivity.png into `out`.

    Parameters
    ----------
    result : dict
        `robustness.summary`'s result.
    scores : dict
        `robustness.run_chunks`' arrays (for the histogram).
    out : str or path-like
        The directory (made if missing).

    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'report.md').write_text(markdown(result), encoding='utf-8')
    (out / 'report.json').write_text(json.dumps(result, indent=1) + '\n', encoding='utf-8')
    e = scores['max_abs_error']
    finite = np.isfinite(e)
    title = f"{result['controller']} on {result['robot']}: {result['samples']} scenarios"
    with plots.figure(out / 'max_error.png', 1, 1, (6.4, 3.6), title) as axes:
        a = axes[0, 0]
        if finite.any():
            bins = np.linspace(0.0, e[finite].max() * 1.02 or 1.0, 30)
            for passed, label in ((True, 'passed'), (False, 'failed')):
                chosen = finite & (scores['passed'] == passed)
                a.hist(e[chosen], bins, alpha=0.7, label=f'{label} ({chosen.sum()})')
            a.legend(fontsize=8)
        a.set_xlabel('max |e| over the run (rad)')
        a.set_ylabel('scenarios')
    ranked = [s for s in result['sensitivity'] if s['ks_distance'] is not None][:12]
    with plots.figure(out / 'sensitivity.png', 1, 1, (6.4, 3.6), title) as axes:
        a = axes[0, 0]
        names = [s['component'] for s in ranked][::-1]
        a.barh(names, [s['ks_distance'] for s in ranked][::-1])
        a.set_xlim(0.0, 1.0)
        a.set_xlabel('KS distance, failed against passed')
