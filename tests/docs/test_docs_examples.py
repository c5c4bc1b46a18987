"""Every code block of the README and the docs runs as pasted.

Python blocks (and ``>>>`` sessions) run in order, one namespace per page, in a scratch folder;
a block may be preceded by an HTML comment, invisible on the site, that makes it cheaper for the
test without changing what it shows::

    <!-- docs-test: replace "n=20" "n=4" -->      (applied to the block before it runs)
    <!-- docs-test: skip -- the reason -->

Shell blocks: every ``quadsmc ...`` line is parsed by the command's own argument parser, so a
documented option or choice that does not exist fails here (running them all is the studies'
job; the cheap ones run in tests/integration/test_cli.py)."""

import re
import shlex
from pathlib import Path

import pytest

from quadsmc import cli

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"((?:<!-- docs-test:[^>]*-->\s*\n)*)```(\w+)[^\n]*\n(.*?)```", re.S)
DIRECTIVE = re.compile(r"<!-- docs-test: (replace \"((?:[^\"\\]|\\.)*)\" \"((?:[^\"\\]|\\.)*)\"|skip[^>]*) -->")


def blocks(page: Path):
    """(line, language, code, directives) of every fenced block of a page."""
    text = page.read_text()
    for m in BLOCK.finditer(text):
        line = text[:m.start(2)].count("\n") + 1
        yield line, m.group(2), m.group(3), DIRECTIVE.findall(m.group(1))


def _python_source(language: str, code: str) -> str:
    if language != "pycon":
        return code
    return "\n".join(ln[4:] for ln in code.splitlines() if ln.startswith((">>> ", "... ")))


PYTHON_PAGES = [p for p in PAGES if any(lang in ("python", "pycon") for _, lang, _, _ in blocks(p))]


@pytest.mark.parametrize("page", PYTHON_PAGES, ids=lambda p: p.name)
@pytest.mark.slow
def test_python_blocks_run_as_pasted(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__docs__"}
    for line, language, code, directives in blocks(page):
        if language not in ("python", "pycon"):
            continue
        source = _python_source("pycon" if code.startswith(">>> ") else language, code)
        if any(d[0].startswith("skip") for d in directives):
            continue
        for _, old, new in directives:
            assert old in source, f"{page.name}:{line}: docs-test replace {old!r} matches nothing"
            source = source.replace(old.replace('\\"', '"'), new.replace('\\"', '"'))
        try:
            exec(compile(source, f"{page.name}:{line}", "exec"), namespace)
        except Exception as e:  # the page and line of the failing block, then the error
            raise AssertionError(f"{page.relative_to(ROOT)} line {line}: {type(e).__name__}: {e}") from e


def _commands(code: str):
    """The `quadsmc ...` command lines of a shell block, with continuations joined."""
    joined = re.sub(r"\\\n\s*", " ", code)
    for raw in joined.splitlines():
        text = raw.strip()
        for part in re.split(r"&&|;|\|", text):
            part = part.strip()
            if part.startswith("quadsmc "):
                yield part


INLINE = re.compile(r"`(quadsmc [^`\n]+)`")


def documented_commands(page: Path):
    """(line, command) of every `quadsmc ...` in a page: shell blocks' lines and inline code."""
    text = page.read_text()
    for line, language, code, _ in blocks(page):
        if language in ("bash", "sh", "console", "shell"):
            for command in _commands(code):
                yield line, command
    prose = BLOCK.sub(lambda m: "\n" * m.group(0).count("\n"), text)  # inline code outside the blocks
    for m in INLINE.finditer(prose):
        yield prose[:m.start()].count("\n") + 1, m.group(1)


def test_every_documented_command_line_parses():
    parser = cli.build_parser()
    checked, failures = 0, []
    for page in PAGES:
        for line, command in documented_commands(page):
            where = f"{page.relative_to(ROOT)} line {line}: `{command}`"
            words = shlex.split(command.split(" > ")[0], comments=True)[1:]  # no shell redirection
            # a synopsis's [optional] parts are parsed as given; --help would exit
            words = [w.strip("[]") for w in words if w not in ("--help", "-h")]
            checked += 1
            if len(words) == 1:  # a command named in prose: it must exist
                if words[0] not in parser.subcommands:
                    failures.append(f"{where}: no such command")
                continue
            try:
                _, extra = parser.parse_known_args(words)
            except SystemExit:
                failures.append(f"{where} does not parse")
                continue
            if extra:
                failures.append(f"{where}: unknown {extra}")
    assert not failures, "\n".join(failures)
    assert checked > 40  # the docs are full of commands; a broken extraction finds none


def test_every_readme_section_the_docs_name_exists():
    """A page that sends the reader to the README ("Heading") names a heading the README has."""
    headings = {re.sub(r"\s*\(`[^`]*`\)$", "", h.strip()) for h in re.findall(r"^#+ (.+)$", (ROOT / "README.md").read_text(), re.M)}
    named = [(p.name, m) for p in PAGES[1:] for m in re.findall(r'README \("([^"]+)"\)', p.read_text())]
    assert named, "no page names a README section: the pattern no longer matches the docs"
    missing = [f"{page}: README (\"{h}\")" for page, h in named if h not in headings]
    assert not missing, "\n".join(missing)


def test_the_paper_pages_tables_are_what_their_commands_print(tmp_path):
    """docs/paper.md shows tables under the command that prints them, "(`quadsmc compare ...`):";
    each row of each such table is a line of that command's output today."""
    import subprocess
    import sys

    text = (ROOT / "docs" / "paper.md").read_text()
    shown = re.findall(r"\(`(quadsmc compare[^`]*)`\):\s*\n\s*```text\n(.*?)```", text, re.S)
    assert len(shown) >= 2, "docs/paper.md no longer labels its tables with their commands"
    for i, (command, table) in enumerate(shown):
        args = shlex.split(command)[1:] + ["--no-figures", "--out", str(tmp_path / f"run{i}")]
        out = subprocess.run([sys.executable, "-m", "quadsmc", *args], capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, out.stderr
        printed = {" ".join(ln.split()) for ln in out.stdout.splitlines()}
        for row in table.strip().splitlines():
            assert " ".join(row.split()) in printed, f"docs/paper.md under `{command}`: {row!r} is not what it prints"


def test_the_readme_and_the_home_page_list_every_page_of_the_site():
    """The site's nav is the list of pages; the README's docs table and docs/index.md list each."""
    nav = re.findall(r":\s*([\w-]+\.md)\s*$", (ROOT / "mkdocs.yml").read_text(), re.M)
    assert len(nav) > 10
    readme = (ROOT / "README.md").read_text()
    home = (ROOT / "docs" / "index.md").read_text()
    missing = [f"README.md: docs/{p}" for p in nav if p != "index.md" and f"](docs/{p})" not in readme]
    missing += [f"docs/index.md: {p}" for p in nav if p != "index.md" and f"]({p})" not in home]
    assert not missing, "\n".join(missing)
