"""What the commands write for a reader: Markdown tables and the demo's report."""

from arm_control.studies import analysis, report, scenarios


def test_markdown_table_escapes_bars_in_headings_and_has_a_rule_per_column():
    table = report.markdown_table(['a', 'max |e|'], [[1, 'x'], [2, 'y']]).splitlines()
    assert table == ['| a | max \\|e\\| |', '| --- | --- |', '| 1 | x |', '| 2 | y |']


def metrics(n, value):
    return {k: [value] * n for k in analysis.METRICS}


def test_metrics_markdown_has_a_row_per_run_and_joint():
    lines = report.metrics_markdown({'a': metrics(2, 0.5), 'b': metrics(3, None)}).splitlines()
    assert len(lines) == 2 + 2 + 3
    assert lines[2].startswith('| a | q1 | 0.5 |') and lines[-1].startswith('| b | q3 | - |')
    assert lines[1] == '|' + ' --- |' * (len(analysis.METRICS) + 2)


class Loop:
    """What the report takes of an `identify_loop.Loop`."""

    def markdown(self):
        return 'the figures of the loop'


def test_demo_report_names_each_run_and_the_gap():
    results = {s.name: metrics(2 if s in scenarios.SECTION_7 else 6, 0.1)
               for s in scenarios.SECTION_7 + scenarios.SIX_DOF}
    results['ctc_sine'] = metrics(2, 0.01)
    text = report.demo('run1', False, results, 3e-12, [f'j{i}' for i in range(6)], Loop())
    assert text.startswith('# arm_control demo, run1') and 'Lockstep runs' in text
    assert 'scenarios: 3e-12 rad' in text and '10 times smaller' in text
    for s in scenarios.SECTION_7 + scenarios.SIX_DOF:
        assert f'![{s.name}]({s.name}.png)' in text
    assert 'q1 to q6 are j0, j1, j2, j3, j4, j5.' in text
    assert 'the figures of the loop' in text and '(loop_tracking.png)' in text


def test_largest_gap_is_over_max_and_rms_error_of_every_joint():
    a = {'r': {'max_abs_error': [1.0, 2.0], 'rms_error': [0.5, 0.5]}}
    b = {'r': {'max_abs_error': [1.0, 2.25], 'rms_error': [0.0, 0.5]}}
    assert report.largest_gap(a, b) == 0.5
