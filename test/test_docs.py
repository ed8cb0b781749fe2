"""
The docs hold together.

Every equation the code (or a params file) cites has its anchor in docs/theory.md, every
relative link of the docs and the README reaches a file of the repository (and the heading or
anchor it names), and every piece of code docs/theory.md names exists.
"""

import glob
import importlib
import os
import pkgutil
import re

import pytest

import arm_control
from arm_control.params import declarations

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
THEORY = os.path.join(ROOT, 'docs', 'theory.md')

# 'eq. 38', 'Eq. 34', 'eq. 33-34', 'equation 38'; the plural also lists: 'eqs. 42, 47',
# 'eqs. 42 and 47', 'eqs. 33-34, 36'. A citation may run over a line break of a docstring or a
# comment.
RANGE = r'\d+(?:\s*[-\u2013]\s*\d+)?'
CITATION = re.compile(rf'\b(?:eq\.|equation)\s*({RANGE})|'
                      rf'\b(?:eqs\.|equations)\s*({RANGE}(?:\s*(?:,|\band\b)\s*{RANGE})*)',
                      re.IGNORECASE)
FENCE = re.compile(r'^ {0,3}(```|~~~).*?^ {0,3}\1[^\n]*$', re.MULTILINE | re.DOTALL)
LINK = re.compile(r'!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]*)>?(?:\s+"[^"]*")?\s*\)')
REFERENCE_LINK = re.compile(r'^ {0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$', re.MULTILINE)
ANCHOR = re.compile(r'<a\s+(?:id|name)="([^"]+)"', re.IGNORECASE)
HEADING = re.compile(r'^ {0,3}#{1,6}\s+(.*?)\s*#*\s*$', re.MULTILINE)
CODE_NAME = re.compile(r'`([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+)(?:\(\))?`')
TEST_NAME = re.compile(r'`(test/(?:\w+/)?\w+\.py)::(\w+)`')


def cited_equations(text):
    """Find the equation numbers a text cites: ranges expanded, lists split."""
    numbers = set()
    text = re.sub(r'\n[ \t]*#[ \t]*', ' ', text)      # a comment's continuation lines
    for match in CITATION.finditer(text):
        for part in re.split(r'\s*(?:,|\band\b)\s*', match.group(1) or match.group(2)):
            bounds = [int(b) for b in re.split(r'\s*(?:-|\u2013)\s*', part)]
            numbers.update(range(bounds[0], bounds[-1] + 1))
    return numbers


def prose(markdown):
    """Markdown without its fenced blocks and code spans, where nothing is a link."""
    return re.sub(r'(`+)(?!`).*?(?<!`)\1(?!`)', '', FENCE.sub('', markdown), flags=re.DOTALL)


def slug(heading):
    """Make GitHub's anchor of a heading: the text lowercased, punctuation dropped, spaces '-'."""
    text = re.sub(r'!?\[([^\]]*)\]\([^)]*\)', r'\1', heading)    # a link: its text
    text = re.sub(r'<[^>]+>|[`*]', '', text).strip().lower()
    return re.sub(r'[^\w\- ]', '', text).replace(' ', '-')


def anchors(markdown):
    """Find the anchors of a Markdown page: explicit ids and names, and its headings' slugs."""
    found = set(ANCHOR.findall(markdown))
    seen = {}
    for heading in HEADING.findall(FENCE.sub('', markdown)):
        base = slug(heading)
        count = seen.get(base, 0)
        found.add(base if count == 0 else f'{base}-{count}')
        seen[base] = count + 1
    return found


def read(path):
    with open(path, encoding='utf-8') as f:
        return f.read()


def broken_links(path, root=ROOT):
    """Find the relative links of a Markdown file that reach no file, or no anchor, of `root`."""
    text, here = read(path), os.path.dirname(path)
    targets = LINK.findall(prose(text)) + REFERENCE_LINK.findall(prose(text))
    broken = []
    for target in targets:
        if re.match(r'^[a-z][a-z0-9+.-]*:', target, re.IGNORECASE) or target.startswith('//'):
            continue        # http:, https:, mailto: ...: not a file of the repository
        file, _, fragment = target.partition('#')
        resolved = os.path.normpath(os.path.join(here, file)) if file else path
        inside = os.path.commonpath([root, resolved]) == root
        if not inside or not os.path.exists(resolved):
            broken.append(f'{target}: no such file in the repository')
        elif fragment and resolved.endswith('.md') and fragment not in anchors(read(resolved)):
            broken.append(f'{target}: {os.path.relpath(resolved, root)} has no anchor '
                          f'{fragment!r}')
    return broken


def docs_pages():
    return sorted(glob.glob(os.path.join(ROOT, 'docs', '*.md'))) + [
        os.path.join(ROOT, 'README.md'), os.path.join(ROOT, 'CHANGELOG.md')]


# 'issue 7', 'Issues 3 and 4', 'issue #12', '#12'; not a heading ('## 2'), not another project's
# ('ros2/rclpy#1452'), not an anchor of a link ('page.md#eq-38')
ISSUE = re.compile(r'\bissues?\s+#?\d+|(?<![\w/#&.-])#\d+\b', re.IGNORECASE)


def issue_citations(markdown):
    """Find the issue numbers the prose of a Markdown page cites (code is not prose)."""
    return ISSUE.findall(prose(markdown))


def test_every_equation_the_code_cites_has_its_anchor():
    """The code's docstrings, comments and messages, and the parameter files' comments."""
    sources = glob.glob(os.path.join(ROOT, 'arm_control', '**', '*.py'), recursive=True) + \
        glob.glob(os.path.join(ROOT, 'config', '*.yaml'))
    cited = {}
    for path in sources:
        for number in cited_equations(read(path)):
            cited.setdefault(number, []).append(os.path.relpath(path, ROOT))
    assert cited, 'no equation citations found: the pattern no longer matches the code'
    text = read(THEORY)
    ids = ANCHOR.findall(text)
    assert len(ids) == len(set(ids)), f'docs/theory.md repeats an anchor: {sorted(ids)}'
    have = anchors(text)
    missing = {f'eq-{n}': sorted(set(files)) for n, files in cited.items()
               if f'eq-{n}' not in have}
    assert not missing, f'docs/theory.md lacks the anchors of equations cited in {missing}'


@pytest.mark.parametrize('path', docs_pages(), ids=lambda p: os.path.relpath(p, ROOT))
def test_relative_links_resolve(path):
    assert not broken_links(path)


@pytest.mark.parametrize('path', docs_pages(), ids=lambda p: os.path.relpath(p, ROOT))
def test_no_page_cites_an_issue_number(path):
    """A page says what is true; the history is in CHANGELOG.md and the commits."""
    assert not issue_citations(read(path))


def test_issue_citations_are_read_as_written():
    assert issue_citations('fixed in issue 7, Issues 12 and #3; see #45.') == [
        'issue 7', 'Issues 12', '#3', '#45']
    assert issue_citations('## 2026\n[x](a.md#eq-38) ros2/rclpy#1452 `#9` &#38;') == []


def arm_control_modules():
    """
    Map the names the docs give arm_control's modules by to the modules.

    A module is named by its own name (`closed_form`) or its path under the package
    (`model.closed_form`, `nodes.reference`); where two share a name, it is the shallower one's
    (`reference` is the subpackage, the node is `nodes.reference`).
    """
    modules = {}
    for info in sorted(pkgutil.walk_packages(arm_control.__path__, 'arm_control.'),
                       key=lambda info: (info.name.count('.'), info.name)):
        path = info.name[len('arm_control.'):]
        modules.setdefault(path.rsplit('.', 1)[-1], info.name)
        modules[path] = info.name
    return modules


def test_the_code_and_tests_theory_cites_exist():
    """
    Find each code name and test docs/theory.md names.

    `module.name` in backticks names arm_control code (or a declared parameter, `pd.wn`);
    `test/file.py::test_x` a test that the file defines.
    """
    text = read(THEORY)
    modules = arm_control_modules()
    parameters = {p.name for specs in declarations.NODES.values() for p in specs}
    prefixes = {name.split('.')[0] for name in parameters if '.' in name}
    missing = []
    for name in sorted(set(CODE_NAME.findall(text))):
        parts = name.split('.')
        if name in parameters:
            continue
        known = [k for k in range(len(parts), 0, -1) if '.'.join(parts[:k]) in modules]
        head = parts[0]
        if known:
            rest = parts[known[0]:]
            try:
                obj = importlib.import_module(modules['.'.join(parts[:known[0]])])
                for attribute in rest:
                    obj = getattr(obj, attribute)
            except AttributeError:
                missing.append(name)
        elif head in prefixes:
            missing.append(f'{name} (no such parameter)')
    for path, test in sorted(set(TEST_NAME.findall(text))):
        full = os.path.join(ROOT, path)
        if not os.path.isfile(full) or not re.search(rf'^def {test}\(', read(full), re.MULTILINE):
            missing.append(f'{path}::{test}')
    assert not missing, f'docs/theory.md names what does not exist: {missing}'


def test_equation_citations_are_read_as_written():
    """The citation pattern itself, on the forms the code writes."""
    assert cited_equations('eq. 38') == {38}
    assert cited_equations('Eq. 34 sees') == {34}
    assert cited_equations('(eqs. 33-34)') == {33, 34}
    assert cited_equations('eqs. 42, 47 and eqs. 42 and 47') == {42, 47}
    assert cited_equations('eqs.\n        44, 47') == {44, 47}
    assert cited_equations('# see eqs.\n    #   49-51') == {49, 50, 51}
    assert cited_equations("eq. 39 with eq. 38's gains, 2 zeta; eq. 46, 2 poles") == {38, 39, 46}
    assert cited_equations('eq=False, np.equal(3)') == set()


def test_links_and_anchors_are_read_as_written(tmp_path):
    """broken_links on a page with one link of each kind, good and bad."""
    (tmp_path / 'docs').mkdir()
    (tmp_path / 'docs' / 'a.md').write_text(
        '# Title, here\n<a id="eq-1"></a>\n[ok](#title-here) [ok](b.md#eq-2) '
        '![ok](b.md) [web](https://example.com/x.md)\n`[code](nowhere.md)`\n'
        '```\n[fenced](nowhere.md)\n```\n- item\n\n  ```math\n  [x](nowhere.md)\n  ```\n'
        '[bad](missing.md) [bad](b.md#eq-3) [bad](#nothing) [bad](../../outside.md)\n'
        '[ref]: missing2.md\n', encoding='utf-8')
    (tmp_path / 'docs' / 'b.md').write_text('<a id="eq-2"></a>\n', encoding='utf-8')
    broken = [b.split(':')[0] for b in broken_links(str(tmp_path / 'docs' / 'a.md'),
                                                    str(tmp_path))]
    assert broken == ['missing.md', 'b.md#eq-3', '#nothing', '../../outside.md', 'missing2.md']


def test_the_readme_stays_a_users_page():
    """At most 15,000 characters: what the README does not need goes to docs/."""
    with open(os.path.join(ROOT, 'README.md'), encoding='utf-8') as f:
        text = f.read()
    assert len(text) <= 15_000, len(text)
