"""C++ checks: the C++ test programs and the example, built with CMake against the installed
package exactly as a C++ user would (find_package(quadsmc CONFIG)), then run."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import quadsmc as q

ROOT = Path(__file__).resolve().parents[2]
CMAKE = shutil.which("cmake")
pytestmark = [pytest.mark.skipif(CMAKE is None, reason="cmake is not installed"),
              pytest.mark.slow]  # builds the C++ tests and examples against the installed package


def build(source: Path, build_dir: Path) -> Path:
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    subprocess.run([CMAKE, "-S", str(source), "-B", str(build_dir), *gen, "-DCMAKE_BUILD_TYPE=Release",
                    f"-DCMAKE_PREFIX_PATH={q.cmake_prefix()}"], check=True, capture_output=True, text=True)
    proc = subprocess.run([CMAKE, "--build", str(build_dir), "--parallel", "2"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return build_dir


@pytest.fixture(scope="session")
def cpp_tests(tmp_path_factory):
    return build(ROOT / "tests" / "cpp", tmp_path_factory.mktemp("cpp-tests"))


@pytest.fixture(scope="session")
def examples(tmp_path_factory):
    return build(ROOT / "examples", tmp_path_factory.mktemp("examples"))


def run(exe: Path, *args: str) -> str:
    proc = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_installed_headers_come_from_the_package():
    prefix = q.cmake_prefix().split(";")[0]
    assert (Path(prefix) / "include" / "quadsmc" / "quadsmc.hpp").is_file()
    assert (Path(prefix) / "share" / "cmake" / "quadsmc" / "quadsmcConfig.cmake").is_file()


VECTOR_MATH_PROGRAMS = {"test_channel_packs": "AVX2", "test_batch_engine_sse2": "SSE2", "test_batch_engine_avx2": "AVX2",
                        "test_batch_engine_avx512": "AVX-512"}


@pytest.mark.parametrize("name", ["test_no_allocation", "test_float", "test_firmware_flags", "test_law_set", "test_rk4_stages", "test_metrics",
                                  *VECTOR_MATH_PROGRAMS])
def test_cpp_program_passes(cpp_tests, name):
    if not (cpp_tests / name).exists() and name in VECTOR_MATH_PROGRAMS:
        pytest.skip(f"no {VECTOR_MATH_PROGRAMS[name]} with glibc libmvec here: {name} is not built")
    out = run(cpp_tests / name)
    assert "FAIL" not in out and " 0 failed" in out, out


def parse(text: str) -> dict:
    values = {}
    for line in text.splitlines():
        words = line.split()
        head = words[0]
        for key, value in zip(words[1::2], words[2::2]):
            values[f"{head}.{key}"] = value
    return values


@pytest.mark.parametrize("kind,plant", [("gftsmc", "paper"), ("pid", "rigid_body")])
def test_cpp_example_equals_python(examples, kind, plant):
    cpp = parse(run(examples / "01_paper_scenario", kind, plant))
    py = subprocess.run([sys.executable, str(ROOT / "examples" / "01_paper_scenario.py"), kind, plant],
                        capture_output=True, text=True, check=True, env=dict(os.environ)).stdout
    pyv = parse(py)
    assert cpp.keys() == pyv.keys() and len(cpp) > 20
    for key, value in cpp.items():
        try:
            a, b = float(value), float(pyv[key])
        except ValueError:
            assert value == pyv[key], key
            continue
        # Same headers, different compiler flags (the module uses -O3 and LTO): equal to
        # round-off accumulated over 100,000 steps.
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12), (key, a, b)


def test_c_api_example_builds_from_the_installed_package_and_runs(examples):
    """examples/02_c_api.c links quadsmc::c_api, which the installed package's CMake config
    builds from its installed source: a bad gain is refused by name, and a hover below the set
    point asks for more thrust than the weight and no torque."""
    out = run(examples / "02_c_api")
    assert "refused: position.gftsmc.gamma2[1] must be in (0, 1)" in out
    # the default is the paper vehicle's flight-loop set; the ideal loop's is there by name
    for line, preset in (("robust preset", "robust"), ("default preset", q.DEFAULT_PRESET)):
        alpha, observer = (float(v.split()[0]) for v in out.split(line + ": position alpha ")[1].split("\n")[0].split(", observer "))
        ctl = q.default_controller("gftsmc", preset)
        assert alpha == pytest.approx(ctl.position.alpha[0], rel=1e-6)
        assert observer == pytest.approx(ctl.position_observer_bandwidth, rel=1e-6)
    U = [float(v) for v in out.split("U = ")[1].split()]
    weight = 0.65 * 9.81
    assert "status 0" in out and U[0] > weight and all(abs(u) < 1e-6 for u in U[1:3])


def test_a_users_own_law_runs_in_the_dual_loop_and_the_batch_engine_from_the_installed_package(examples):
    """examples/03_user_law.cpp: a law in the user's own header (examples/my_law.hpp), built
    against the installed package, flies the paper scenario in the scalar closed loop and, written
    on a lane type, in packs of the batch engine with every lane equal to its scalar run; its
    validation names the loop and the axis."""
    out = run(examples / "03_user_law")
    assert "refused by name: attitude.phi[2] must be in [1e-6, 1e6]" in out
    lines = [ln for ln in out.splitlines() if ln.startswith("mass x")]
    assert len(lines) == 4 and all(ln.endswith(" ok") and ": ok," in ln for ln in lines)
    nominal = next(ln for ln in lines if ln.startswith("mass x1.0"))
    errors = [float(v) for v in nominal.split("wind x ")[1].split(" mm")[0].replace("y ", "").replace("z ", "").split()]
    assert all(0.1 < e < 50 for e in errors)  # mm: it tracks through the wind
