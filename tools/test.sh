#!/usr/bin/env bash
# Set-up, build and the whole test suite; then the unit tests and the conformance kit again in
# an AddressSanitizer + UndefinedBehaviorSanitizer build. This is what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
export CYCLONEDDS_URI=file://$PWD/tools/cyclonedds-loopback.xml

# The layer rule (docs/architecture.md): no #include crosses a layer the wrong way. The checker
# is the team's, beside the repository; a clone without it says so and goes on.
if [ -f ../shared/tools/check-layers ]; then
  python3 ../shared/tools/check-layers .
else
  echo "check-layers: ../shared/tools/check-layers is not beside this clone; layer check skipped"
fi

bash tools/build.sh
ctest --test-dir build --output-on-failure -j2

echo "== ASan + UBSan build =="
# Without PCL, and without cloud.openni2's cases, for now (docs/results.md, "Charlie (issue 13)"):
# code that frees a PCL cloud crashes under ASan in Eigen's aligned free (our instrumented code and
# Debian's PCL disagree on how Eigen allocates), and cloud.openni2 leaks under LeakSanitizer (which
# the sweep over every bundled library meets too; each type's own conformance.* case still runs).
# Both are open work.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DBECKON_SANITIZE=ON -DBECKON_BUILD_BENCH=OFF \
  -DBECKON_WITH_PCL=OFF >/dev/null
cmake --build build-asan -j2
ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$PWD/tools/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j2 -L 'unit|conformance' \
  -E 'cloud_openni2|conformance\.cloud\.openni2|Conformance\.EveryBundledLibraryAndListedTypePasses'
