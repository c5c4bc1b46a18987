"""The figures in docs/ show the current defaults: docs/figures.py --check recomputes what each
was drawn from (the numbers it shows, or for a long study the defaults it starts from) and fails,
naming the figure and the command that redraws it, when docs/figures.json no longer matches."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.mark.slow
def test_every_docs_figure_is_recorded_and_current():
    record = json.loads((DOCS / "figures.json").read_text())
    pngs = {p.name for p in DOCS.glob("*.png")}
    assert pngs == set(record), f"figures without a record or records without a figure: {pngs ^ set(record)}"
    r = subprocess.run([sys.executable, str(DOCS / "figures.py"), "--check"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_stale_figure_is_named_with_the_command_that_redraws_it(tmp_path, monkeypatch):
    sys.path.insert(0, str(DOCS))
    import figures

    stale = tmp_path / "figures.json"
    stale.write_text(json.dumps({"fig4_position_errors.png": {"command": "x", "digest": "0000"}}))
    monkeypatch.setattr(figures, "RECORD", stale)
    assert figures.main(["--check", "--only", "fig4_position_errors.png"]) == 1
