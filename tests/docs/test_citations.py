"""Every citation of the project's documents points at a section that exists.

The code, the tests and the pages cite docs/theory.md, docs/design.md and docs/methods.md by
anchor name (``docs/theory.md#gftsmc``), so moving or renumbering a section cannot silently
orphan a citation: every ``<page>.md#<anchor>`` in a tracked file must name an ``<a id>`` or a
heading of that page, and no section-number citation ("§7.1") of those pages may come back."""

import re
import subprocess
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
CITED = re.compile(r"(?<![\w/.-])((?:docs/)?)([A-Za-z_][\w-]*)\.md#([A-Za-z0-9_-]+)")
# "§" is still right after the paper and the military standards the wind model follows
SECTION_NUMBER = re.compile(r"(?<!paper )(?<!MIL-F-8785C )(?<!Appendix )§ ?\d")
TEXT = {".py", ".pyi", ".hpp", ".cpp", ".h", ".c", ".md", ".toml", ".yml", ".cmake", ".txt", ".sh", ""}


def slugify(text: str, sep: str = "-") -> str:
    """A heading's id as MkDocs' toc gives it (Python-Markdown's default slugify)."""
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    return re.sub(r"[-\s]+", sep, re.sub(r"[^\w\s-]", "", text).strip().lower())


def tracked_text_files():
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for name in names:
        path = ROOT / name
        if path.suffix in TEXT and path.is_file():
            yield name, path.read_text(errors="replace")


def anchors(page: Path) -> set:
    """The ids a page defines: explicit ``<a id="...">`` and the headings' slugs (MkDocs' toc)."""
    text = re.sub(r"^```.*?^```", "", page.read_text(), flags=re.S | re.M)
    ids = set(re.findall(r'<a id="([^"]+)"></a>', text))
    ids |= {slugify(m.strip().rstrip("#").strip(), "-") for m in re.findall(r"^#{1,6} (.*)$", text, flags=re.M)}
    return ids


def citations():
    if not (ROOT / ".git").exists():
        pytest.skip("needs the git checkout (the tracked files are the ones checked)")
    for name, text in tracked_text_files():
        for m in CITED.finditer(text):
            prefix, page, anchor = m.groups()
            target = (DOCS / f"{page}.md") if (prefix or name.startswith("docs/") or (DOCS / f"{page}.md").exists()) \
                else ROOT / f"{page}.md"
            line = text[:m.start()].count("\n") + 1
            yield f"{name}:{line}", target, anchor


def test_every_cited_anchor_exists():
    known = {}
    missing = []
    count = 0
    for where, target, anchor in citations():
        count += 1
        if not target.exists():
            missing.append(f"{where}: {target.relative_to(ROOT)} does not exist")
            continue
        ids = known.setdefault(target, anchors(target))
        if anchor not in ids:
            missing.append(f"{where}: {target.relative_to(ROOT)} has no section '#{anchor}'")
    assert count > 200, f"only {count} citations found: the pattern no longer matches how the code cites"
    assert not missing, "\n".join(missing)


def test_the_documents_are_cited_by_anchor_not_by_section_number():
    numbered = [f"{name}:{text[:m.start()].count(chr(10)) + 1}: {text[m.start():m.start() + 30]!r}"
                for name, text in tracked_text_files() if name != "tests/docs/test_citations.py"
                for m in SECTION_NUMBER.finditer(text)]
    assert not numbered, "cite docs/theory.md, design.md or methods.md by anchor:\n" + "\n".join(numbered)


def test_each_documents_sections_have_stable_anchors():
    """Every section of the three documents carries an explicit anchor, so a heading's wording
    can change without breaking a citation."""
    for page in ("theory", "design", "methods"):
        text = (DOCS / f"{page}.md").read_text()
        lines = text.splitlines()
        fenced = False
        for i, line in enumerate(lines):
            fenced ^= line.startswith("```")
            if not fenced and re.match(r"^#{2,3} ", line):
                before = [ln for ln in lines[max(0, i - 2):i] if ln.strip()]
                assert before and re.fullmatch(r'<a id="[a-z0-9-]+"></a>', before[-1]), \
                    f"docs/{page}.md:{i + 1}: '{line}' has no <a id=...> anchor above it"
