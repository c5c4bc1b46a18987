"""What the whole suite shares.

The tests are in folders by level: unit (a law, the plant, a metric against hand-derived values),
integration (closed loops, engines, the CLI, scenario files, RotorPy), fmu (the FMUs under every
importer), studies (Monte Carlo, tuning, the verdict, Pareto fronts), embedded (the C++ programs
and the Cortex-M4F firmware) and docs (the documentation and the mutation list against the code).

`slow` marks the tests that build C++ or firmware, fly RotorPy, drive an external tool or run a
study end to end: `python -m pytest tests -m "not slow"` is the quick loop while editing; CI runs
everything."""

import os
import subprocess
import sys

# drone-models (the Crazyflie's published dynamics, tests/unit/test_crazyflie.py) refuses to import
# once scipy is loaded without SciPy's array-API mode; set before any test module imports scipy
os.environ.setdefault("SCIPY_ARRAY_API", "1")

import pytest

import quadsmc as q


def _run_quadsmc(*args: str, cwd=None, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "quadsmc", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


@pytest.fixture
def run_quadsmc():
    """The `quadsmc` command as a user runs it, in a fresh interpreter: run_quadsmc("robust",
    "--draws", 6, cwd=tmp_path) -> CompletedProcess with text stdout and stderr."""
    return _run_quadsmc


@pytest.fixture
def paper() -> q.Scenario:
    """The paper scenario (spiral, 10 s, wind from 5 s)."""
    return q.Scenario.paper()


@pytest.fixture
def short_paper(paper) -> q.Scenario:
    """The paper scenario cut to 2 s, its wind from 1 s: a run with both phases in a tenth of the time."""
    return paper.replace(duration=2.0, disturbance=paper.disturbance.replace(t_on=1.0))
