#!/usr/bin/env bash
# The minimal build: every optional library OFF (cmake/BeckonDependencies.cmake), so the host,
# the SDK, lib/, the tools and the light plugins build with Cyclone DDS, yaml-cpp and the
# header-only libraries alone. Then what it built must run the typed demo deployment, and no file
# of it may link an optional library.
#   minimal_build.sh CMAKE SOURCE_DIR BUILD_DIR
set -euo pipefail
cmake=$1 src=$2 out=$3
rm -rf "$out"
"$cmake" -S "$src" -B "$out" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBECKON_BUILD_TESTS=OFF -DBECKON_BUILD_BENCH=OFF \
  -DBECKON_WITH_POCKETSPHINX=OFF -DBECKON_WITH_ESPEAK=OFF -DBECKON_WITH_OPENCV=OFF -DBECKON_WITH_SNDFILE=OFF \
  -DBECKON_WITH_ALSA=OFF -DBECKON_WITH_OPENNI2=OFF -DBECKON_WITH_PCL=OFF -DBECKON_WITH_BEAST=OFF >/dev/null
"$cmake" --build "$out" -j2 >/dev/null

fail() { echo "minimal build: $*" >&2; exit 1; }
optional='libopencv|libpocketsphinx|libsphinxbase|libespeak|libsndfile|libsoxr|libasound|libOpenNI2|libpcl'
for f in "$out"/bin/* "$out"/lib/*.so* "$out"/lib/beckon/plugins/*.so; do
  if ldd "$f" | grep -Eq "$optional"; then fail "$f links $(ldd "$f" | grep -Eo "$optional" | sort -u | tr '\n' ' ')"; fi
done
export BECKON_REGISTRY="$out/registry.json"
plugins=$("$out/bin/beckon" plugins)
for t in text.console intent.keywords intent.grammar backend.diffdrive_sim backend.turtlebot fusion.integrator gesture.dtw; do
  grep -q "^$t " <<<"$plugins" || fail "plugin type $t is missing:"$'\n'"$plugins"
done
for t in speech.pocketsphinx output.espeak audio.file audio.alsa skeleton.openni2 backend.navigation_sim \
  gesture.handpose cloud.file backend.charlie backend.charlie_sim; do
  if grep -q "^$t " <<<"$plugins"; then fail "$t was built although its library is OFF"; fi
done
run=$("$out/bin/beckon" run "$src/configs/demo.yaml" --clock replay 2>&1) || fail "the demo deployment failed:"$'\n'"$run"
grep -q "robot: done forward 0.500 m" <<<"$run" || fail "the demo did not drive:"$'\n'"$run"
# An evaluator whose library is left out says so, with exit 2.
set +e
msg=$("$out/bin/beckon" eval speech --grammar x --labels y 2>&1); rc=$?
set -e
[ "$rc" = 2 ] && grep -q "built without pocketsphinx" <<<"$msg" || fail "eval speech in the minimal build: rc $rc: $msg"
echo "minimal build: $(ls "$out"/lib/beckon/plugins | wc -l) plugin libraries, the demo ran, no optional library linked"
