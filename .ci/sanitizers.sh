#!/usr/bin/env bash
# Standing memory/UB checks, run by .ci/run inside its virtual environment:
#  - the C++ test programs and the example built with -fsanitize=address,undefined and run;
#  - the FMU libraries built the same way, driven by the fmpy FMU tests and the fuzzer with
#    the ASan runtime preloaded into Python;
#  - valgrind memcheck on the (unsanitized) C++ example: zero errors, zero leaks.
set -euo pipefail
cd "$(dirname "$0")/.."

SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all"
PREFIX="$(python -m quadsmc --cmake-prefix)"
GEN=(-G Ninja)
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

echo "-- sanitized C++ checks"
cmake -S tests/cpp -B build-asan/cpp "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_EXE_LINKER_FLAGS="$SAN" -DCMAKE_PREFIX_PATH="$PREFIX" >/dev/null
cmake --build build-asan/cpp --parallel 2 >/dev/null
for t in test_no_allocation test_float test_firmware_flags test_rk4_stages test_metrics; do
  build-asan/cpp/$t > build-asan/cpp/$t.txt
  tail -1 build-asan/cpp/$t.txt
done
# the batch engine at each pack width and the channel packs, where this CPU runs them
for t in test_channel_packs test_batch_engine_sse2 test_batch_engine_avx2 test_batch_engine_avx512; do
  if [ -x build-asan/cpp/$t ]; then
    build-asan/cpp/$t > build-asan/cpp/$t.txt
    tail -1 build-asan/cpp/$t.txt
  else
    echo "$t: not built here (no such instruction set with glibc libmvec)"
  fi
done

echo "-- sanitized example"
cmake -S examples -B build-asan/examples "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_EXE_LINKER_FLAGS="$SAN" -DCMAKE_PREFIX_PATH="$PREFIX" >/dev/null
cmake --build build-asan/examples --parallel 2 >/dev/null
for k in gftsmc ntsmc smc pid; do
  build-asan/examples/01_paper_scenario $k rigid_body > build-asan/examples/$k.txt
  head -1 build-asan/examples/$k.txt
done

echo "-- sanitized FMUs under fmpy"
cmake -S . -B build-asan/fmu "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQUADSMC_BUILD_PYTHON=OFF \
  -DQUADSMC_BUILD_FMUS=ON -DPython_EXECUTABLE="$(command -v python)" -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DQUADSMC_FMU_EXTRA_FLAGS="$SAN" >/dev/null
cmake --build build-asan/fmu --target fmus --parallel 2 >/dev/null
# Python itself is not built with ASan: leaks are checked in the C++ programs, not here.
QUADSMC_FMU_DIR="$PWD/build-asan/fmu/fmus" \
  LD_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so)" \
  ASAN_OPTIONS="abort_on_error=1:detect_leaks=0" \
  python -m pytest tests/fmu/test_fmu.py tests/fmu/test_fmu_fuzz.py -q -p no:cacheprovider

echo "-- valgrind memcheck on the C++ example"
cmake -S examples -B build-valgrind "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_PREFIX_PATH="$PREFIX" >/dev/null
cmake --build build-valgrind >/dev/null
valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect,possible --show-leak-kinds=all \
  -q build-valgrind/01_paper_scenario gftsmc paper 6 > build-valgrind/example.txt
head -1 build-valgrind/example.txt
echo "sanitizers and memcheck: clean"
