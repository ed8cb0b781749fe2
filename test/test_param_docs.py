"""
Test that the parameter reference is what `make docs` writes from the one table.

The reference is docs/parameters.md, config/arm.yaml's values and comments, and the README's
tables between their marker lines.
"""

import dataclasses
import os
import re
import shutil

from arm_control import param_docs

FILES = (param_docs.PAGE, param_docs.ARM_YAML, param_docs.README)


def test_the_committed_reference_is_the_table():
    assert param_docs.stale() == [], '\n'.join(param_docs.stale())


def test_make_docs_writes_it():
    with open(os.path.join(param_docs.ROOT, 'Makefile'), encoding='utf-8') as f:
        make = f.read()
    assert re.search(r'^docs:.*\n\t\$\(PY\) -m arm_control\.param_docs$', make, re.MULTILINE)


def copy_of_the_reference(tmp_path):
    for path in FILES:
        os.makedirs(tmp_path / os.path.dirname(path), exist_ok=True)
        shutil.copy(os.path.join(param_docs.ROOT, path), tmp_path / path)
    return tmp_path


def test_a_description_edited_in_the_table_makes_every_file_stale(tmp_path, monkeypatch):
    root = copy_of_the_reference(tmp_path)
    assert param_docs.stale(root) == []
    sections = [(name, tuple(dataclasses.replace(p, description=p.description + ' (edited)')
                             if p.name == 'pd.wn' else p for p in specs))
                for name, specs in param_docs.SECTIONS]
    monkeypatch.setattr(param_docs, 'SECTIONS', tuple(sections))
    stale = param_docs.stale(root)
    assert len(stale) == 3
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
    edit(root / param_docs.ARM_YAML, 'natural frequency', 'natural frequencies')
    assert param_docs.stale(root) == [
        f'{param_docs.ARM_YAML} differs from arm_control/param_table.py: run `make docs`']
    assert param_docs.main(['--root', str(root)]) == 0
    assert param_docs.stale(root) == []
    edit(root / param_docs.PAGE, '| `pd.wn` |', '| `pd.wn ` |')
    assert [line.split()[0] for line in param_docs.stale(root)] == [param_docs.PAGE]


def test_a_missing_marker_is_named(tmp_path):
    root = copy_of_the_reference(tmp_path)
    edit(root / param_docs.README, '<!-- END generated: reference parameters -->', '')
    stale = param_docs.stale(root)
    assert len(stale) == 1
    assert stale[0].startswith('README.md: no <!-- BEGIN generated: reference parameters -->')
    assert param_docs.main(['--root', str(root)]) == 2
    edit(root / param_docs.ARM_YAML, param_docs.GENERATED, '')
    assert param_docs.stale(root)[0].startswith('config/arm.yaml: no line')
