"""The mutation-testing list (tests/mutation/mutants.toml) still applies to the code: every mutant's
text occurs exactly once in its file and its focus tests exist, so the harness cannot silently
test nothing after a refactor. (Running the mutants is `python tests/mutation/run.py`; CI runs its
--ci sample.)"""

import importlib.util
import sys
from pathlib import Path

import pytest

HARNESS = Path(__file__).resolve().parents[1] / "mutation" / "run.py"


def harness():
    spec = importlib.util.spec_from_file_location("mutation_run", HARNESS)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def test_every_mutant_applies_once_and_the_list_covers_each_layer():
    mutants = harness().load()
    assert len(mutants) >= 40
    files = {m.file for m in mutants}
    for layer in ("cpp/include/quadsmc/laws.hpp", "cpp/include/quadsmc/plant.hpp", "cpp/include/quadsmc/mixing.hpp",
                  "cpp/include/quadsmc/controller.hpp", "cpp/include/quadsmc/metrics.hpp",
                  "cpp/include/quadsmc/disturbance.hpp", "cpp/include/quadsmc/reference.hpp",
                  "cpp/include/quadsmc/actuators.hpp", "cpp/include/quadsmc/batch.hpp", "cpp/include/quadsmc/lanes.hpp",
                  "cpp/src/quadsmc_c.cpp", "python/quadsmc/study.py", "python/quadsmc/tune.py"):
        assert layer in files, layer
    assert any(f.startswith("fmu/") for f in files)
    for m in mutants:
        assert m.find != m.replace and m.what, m.id
    assert 1 <= sum(m.ci for m in mutants) <= 5  # the CI sample stays small


def test_a_list_that_no_longer_applies_is_refused(tmp_path):
    bad = tmp_path / "mutants.toml"
    bad.write_text('[[mutant]]\nid = "gone"\nfile = "cpp/include/quadsmc/laws.hpp"\nfind = "no such text"\n'
                   'replace = "x"\nwhat = "a mutant of code that changed"\n')
    with pytest.raises(SystemExit, match="occurs 0 times"):
        harness().load(bad)
