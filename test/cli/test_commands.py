"""The subcommands that run the arm (`cli.commands`): what a run validates and builds."""

from arm_control.params.declarations import TYPES
from arm_control.sim import simulate
from support import record_builds, run_main


def test_simulate_validates_each_node_once_and_runs_what_it_checked(monkeypatch, capsys):
    """
    Simulate validates the plant's, controller's and reference's values once, options in.

    It builds one plant, whose step is checked and which it runs; one law of each type, all
    checked, of which it runs the one of --controller; one model per node.
    """
    made, ran, real = record_builds(monkeypatch), [], simulate.simulate

    def recorded(plant, law, *args):
        ran.append((plant, law))
        return real(plant, law, *args)
    monkeypatch.setattr(simulate, 'simulate', recorded)
    code, _, err = run_main(['simulate', '--robot', 'ur5_like', '--controller', 'ctc',
                             '--payload', '0.1', '--duration', '0.05'], capsys)
    assert code == 0, err
    (plant, law), = ran
    assert made['plant'] == made['step checked'] == [plant]
    assert sorted(kind for kind, _ in made['law']) == sorted(TYPES)
    assert law is dict(made['law'])['ctc']
    assert sorted(made['validated']) == ['controller', 'plant', 'reference']
    assert len(made['model']) == 3
