"""
Test that the parameter reference is what `make docs` writes from the one table.

The reference is docs/parameters.md and config/arm.yaml's values and comments.
"""

import dataclasses
import os
import re
import shutil

from arm_control.params import docs, yaml_text

FILES = (docs.PAGE, docs.ARM_YAML)


def test_the_committed_reference_is_the_table():
    assert docs.stale() == [], '\n'.join(docs.stale())


def test_make_docs_writes_it():
    with open(os.path.join(docs.ROOT, 'Makefile'), encoding='utf-8') as f:
        make = f.read()
    assert re.search(r'^docs:.*\n\t\$\(PY\) -m arm_control\.params\.docs$', make, re.MULTILINE)


def copy_of_the_reference(tmp_path):
    for path in FILES:
        os.makedirs(tmp_path / os.path.dirname(path), exist_ok=True)
        shutil.copy(os.path.join(docs.ROOT, path), tmp_path / path)
    return tmp_path


def test_a_description_edited_in_the_table_makes_every_file_stale(tmp_path, monkeypatch):
    root = copy_of_the_reference(tmp_path)
    assert docs.stale(root) == []
    sections = [(name, tuple(dataclasses.replace(p, description=p.description + ' (edited)')
                             if p.name == 'pd.wn' else p for p in specs))
                for name, specs in docs.SECTIONS]
    monkeypatch.setattr(docs, 'SECTIONS', tuple(sections))
    stale = docs.stale(root)
    assert len(stale) == 2
    for path, line in zip(FILES, stale):
        assert line.startswith(path) and 'make docs' in line


def edit(path, old, new):
    with open(path, encoding='utf-8') as f:
        text = f.read()
    assert old in text
    with open(path, 'w', encoding='utf-8') as f:
        f.write(text.replace(old, new, 1))


def test_a_generated_file_edited_by_hand_is_stale(tmp_path):
    root = copy_of_the_reference(tmp_path)
    edit(root / docs.ARM_YAML, 'natural frequency', 'natural frequencies')
    assert docs.stale(root) == [
        f'{docs.ARM_YAML} differs from arm_control/params/declarations.py: run `make docs`']
    assert docs.main(['--root', str(root)]) == 0
    assert docs.stale(root) == []
    edit(root / docs.PAGE, '| `pd.wn` |', '| `pd.wn ` |')
    assert [line.split()[0] for line in docs.stale(root)] == [docs.PAGE]


def test_a_missing_marker_is_named(tmp_path):
    root = copy_of_the_reference(tmp_path)
    edit(root / docs.ARM_YAML, docs.GENERATED, '')
    stale = docs.stale(root)
    assert len(stale) == 1 and stale[0].startswith('config/arm.yaml: no line')
    assert docs.main(['--root', str(root)]) == 2


def test_every_value_of_arm_yaml_is_where_a_p_after_it_overrides_it(tmp_path):
    """All under /**, where -p is too; each node reads its own values from it, nothing else."""
    from arm_control.params import declarations, files
    text = docs.arm_yaml(open(os.path.join(docs.ROOT, docs.ARM_YAML)).read())
    path = tmp_path / 'arm.yaml'
    path.write_text(text)
    for node, specs in declarations.NODES.items():
        values = files.given(['--ros-args', '--params-file', str(path), '-p',
                              'x:=1'], f'/{node}')
        assert {v.section for v in values} == {'/**', None}
        assert {p.name for p in specs} <= {v.name for v in values}


def test_a_name_nodes_declare_differently_is_in_each_node_s_section(tmp_path, monkeypatch):
    """diagnostics.period of 2 s on the controller alone: not under /**, but in both sections."""
    from arm_control.params import files
    sections = [(name, tuple(dataclasses.replace(p, default=2.0)
                             if (name, p.name) == ('controller', 'diagnostics.period') else p
                             for p in specs))
                for name, specs in docs.SECTIONS]
    monkeypatch.setattr(docs, 'SECTIONS', tuple(sections))
    laid_out = docs.arm_sections()
    assert [section for section, _ in laid_out] == ['/**', 'plant', 'controller']
    path = tmp_path / 'arm.yaml'
    path.write_text(''.join(yaml_text.yaml_section(s, blocks) for s, blocks in laid_out))
    for node, period in (('plant', 1.0), ('controller', 2.0)):
        values = files.given(['--ros-args', '--params-file', str(path)], f'/{node}')
        assert [(v.section, v.value) for v in values if v.name == 'diagnostics.period'] == [
            (node, period)]
