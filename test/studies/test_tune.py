"""`arm-control tune`: the source's trial-and-error rules, automated on the batched simulator."""

import numpy as np
import pytest

from arm_control.studies import analysis, offline, tune
from arm_control.sim import arm_plant, simulate
from arm_control.configure import builders, validation
from arm_control.cli import command_line, commands
from arm_control.control import computed_torque, ctc_design


def defaults():
    return commands.load_all(None)


def test_wn_sweep_picks_the_first_value_within_both_bounds():
    """Every earlier candidate misses a bound; the chosen one meets both; near the source's 12."""
    sweep = tune.sweep_wn(*defaults(), np.arange(2.0, 20.5, 0.5))
    settle, saturated = sweep.figures['settling (s)'], sweep.figures['saturated']
    i = sweep.chosen
    assert settle[i] <= 1.0 and saturated[i] <= 0.1
    assert all(not (settle[k] <= 1.0 and saturated[k] <= 0.1) for k in range(i))
    assert 10.0 <= sweep.value <= 13.0              # the source chose 12 by hand


def test_wn_sweep_batch_agrees_with_a_single_run():
    """The batch's settling figure for one wn equals that of a single PD run with its gains."""
    plant_p, ctrl_p, ref_p = defaults()
    sweep = tune.sweep_wn(plant_p, ctrl_p, ref_p, [8.0, 12.0])
    run = offline.run(plant_p, ctrl_p.replace({'pd.wn': [12.0, 12.0]}), ref_p, duration=5.0)
    single = np.max(analysis.settling_time(run.t, run.q, run.q[-1], run.q[-1] - run.q[0]))
    assert sweep.figures['settling (s)'][1] == pytest.approx(single, abs=1e-12)


def test_wn_sweep_refuses_bounds_nothing_meets():
    with pytest.raises(ValueError, match='no wn'):
        tune.sweep_wn(*defaults(), [1.0, 2.0], settle=0.1)


@pytest.mark.parametrize('error, chosen', [
    ([5.0, 4.0, 3.0, 3.5, 1.0], 2),                 # the source's rule: keep the previous value
    ([5.0, 4.0, 3.0, 2.0], 3),                      # never grows: the last
    ([1e-14, 3e-15, 8e-15, 2e-15], 3),              # growth within rounding is no growth
    ([1.0, 1.005, 0.9], 2)])                        # nor is growth under 1 %
def test_before_increase(error, chosen):
    assert tune.before_increase(error) == chosen


def test_ki_sweep_reduces_the_error_a_payload_leaves():
    """With a payload the model lacks, more integral gain lowers CTC's steady-state error."""
    plant_p, ctrl_p, ref_p = defaults()
    sweep = tune.sweep_ki(plant_p.replace({'arm.payload': 0.05}), ctrl_p, ref_p, [0.0, 0.3, 0.6],
                          duration=10.0)
    error = sweep.figures['steady-state |e| (rad)']
    assert error[0] > 1e-3 and np.all(np.diff(error) < 0)
    # each figure is the single CTC run's, from the batch
    model = builders.build_model(ctrl_p)
    law = computed_torque.CTC(model, ctc_design.ctc_state_feedback(ctrl_p.ctc.poles),
                              [0.6, 0.6], ctrl_p.torque_limit)
    plant = arm_plant.Plant(builders.build_model(plant_p.replace({'arm.payload': 0.05})))
    run = simulate.simulate(plant, law, offline.reference_of(ref_p), 10.0)
    single = np.max(analysis.metrics(run)['steady_state_error'])
    assert error[2] == pytest.approx(single, rel=1e-9)


def test_tune_command_writes_a_params_file_the_nodes_read(tmp_path, capsys):
    """`tune wn --write` gives a params file whose pd.wn is the choice; the plot is written."""
    out, plot = tmp_path / 'wn.yaml', tmp_path / 'wn.png'
    assert command_line.main(['tune', 'wn', '--from', '10', '--to', '13', '--step', '0.5',
                              '--write', str(out), '--plot', str(plot)]) == 0
    text = capsys.readouterr().out
    chosen = float(text.split('chosen pd.wn = ')[1].split()[0])
    assert validation.load(out, 'controller').pd.wn == [chosen, chosen]
    assert plot.read_bytes()[:4] == b'\x89PNG'
    argv = ['tune', 'ki', '--from', '0.1', '--to', '0.3', '--duration', '2']
    assert command_line.main(argv) == 0
    assert 'chosen ctc.ki = ' in capsys.readouterr().out
