"""The loop closed on an identified arm, offline: a short case of `identify_loop.study`."""

import json

from arm_control import robots
from arm_control.cli import commands
from arm_control.studies import identify_loop


def test_ctc_with_the_identified_urdf_tracks_as_the_true_model_and_far_better_than_nominal(
        tmp_path):
    """The source's arm with 0.1 kg its URDF lacks, 1 s series: identify, check, track."""
    case = identify_loop.Case(robots.SOURCE, payload=0.1, duration=1.0, iterations=1)
    loop = identify_loop.study(case, commands.read_all(None, robots.SOURCE), tmp_path,
                               identify_loop.offline_recorder(tmp_path))
    gain, cost = loop.ratios
    assert gain > 20 * identify_loop.AT_LEAST and cost < 1.1 and loop.met, loop.text()
    for name in ('fit', 'check', 'nominal', 'identified', 'true'):
        assert (tmp_path / f'loop_{name}' / 'metadata.yaml').exists()     # every run a bag
    assert max(loop.identified.validation) < 1e-4 * max(loop.identified.torque_rms)
    assert loop.consistent < 1e-4
    assert loop.urdf == tmp_path / 'identified.urdf' and '<dynamics' in loop.urdf.read_text()
    identify_loop.write(loop, tmp_path)
    figures = json.loads((tmp_path / 'loop.json').read_text())
    assert figures['met'] and figures['rms_error']['identified'] == loop.rms['identified'].tolist()
    assert (tmp_path / 'tracking.png').read_bytes()[:4] == b'\x89PNG'
