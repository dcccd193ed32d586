#!/usr/bin/env bash
# The out-of-tree example against a clean install: install the build into a temporary prefix,
# build examples/third_party_plugin with find_package(beckon) from that prefix only, then certify
# and inspect the result with the installed beckon.
#   install_example.sh CMAKE BUILD_DIR SOURCE_DIR
set -euo pipefail
cmake_exe=$1 build_dir=$2 source_dir=$3

work=$(mktemp -d "${TMPDIR:-/tmp}/beckon-install-XXXXXX")
ok=0
cleanup() { if [ "$ok" = 1 ]; then rm -rf "$work"; else echo "keeping $work (the test failed)"; fi; }
trap cleanup EXIT
prefix=$work/prefix

fail() { echo "FAIL: $*"; exit 1; }
step() { echo "== $*"; }

step "install $build_dir into $prefix"
"$cmake_exe" --install "$build_dir" --prefix "$prefix" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
[ -x "$prefix/bin/beckon" ] || fail "no $prefix/bin/beckon"
[ -f "$prefix/lib/cmake/beckon/beckonConfig.cmake" ] || ls -R "$prefix" | head -50

# Nothing installed may point back into the build tree.
if ldd "$prefix/bin/beckon" | grep -F "$build_dir/"; then fail "installed beckon loads libraries from the build tree"; fi
ldd "$prefix/bin/beckon" | grep -q "not found" && { ldd "$prefix/bin/beckon"; fail "installed beckon misses libraries"; }

step "the installed beckon finds the installed bundled plugins"
env -u BECKON_PLUGIN_PATH "$prefix/bin/beckon" plugins --json > "$work/plugins.json"
for t in text.console intent.keywords backend.diffdrive_sim; do
  jq -e --arg t "$t" --arg p "$prefix/" 'any(.[]; .type == $t and (.library | startswith($p)))' "$work/plugins.json" > /dev/null ||
    { cat "$work/plugins.json"; fail "$t is not found in $prefix"; }
done

step "configure and build examples/third_party_plugin against $prefix"
"$cmake_exe" -S "$source_dir/examples/third_party_plugin" -B "$work/greeter" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure of the example"; }
found=$(sed -n 's/^beckon_DIR:[A-Z]*=//p' "$work/greeter/CMakeCache.txt")
[ "$(realpath "$found")" = "$(realpath "$prefix/lib/cmake/beckon")" ] || fail "find_package(beckon) used '$found', not the prefix"
"$cmake_exe" --build "$work/greeter" -j2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build of the example"; }
lib=$(find "$work/greeter" -name 'libbeckon_greeter.so' -print -quit)
[ -n "$lib" ] || fail "no libbeckon_greeter.so was built"
# Only the entry point is exported.
exported=$(nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBRVW]$/ {print $3}' | grep -v '^_' || true)
[ "$exported" = "beckon_plugin_library" ] || fail "the plugin exports more than its entry point: $exported"

step "beckon check $lib"
env -u BECKON_PLUGIN_PATH "$prefix/bin/beckon" check "$lib" | tee "$work/check.txt" || fail "beckon check $lib"
grep -q "example.greeter" "$work/check.txt" || fail "check did not report example.greeter"
grep -q "=> conformant" "$work/check.txt" || fail "check did not say conformant"

step "the example's own GoogleTest suite links beckon::conformance_gtest and passes"
[ -x "$work/greeter/greeter_conformance" ] || fail "greeter_conformance was not built (beckon::conformance_gtest missing?)"
(cd "$work/greeter" && ctest --output-on-failure) > "$work/ctest.log" 2>&1 || { cat "$work/ctest.log"; fail "greeter_conformance"; }
grep -q "100% tests passed" "$work/ctest.log" || { cat "$work/ctest.log"; fail "greeter_conformance did not pass"; }

step "BECKON_PLUGIN_PATH=... beckon inspect example.greeter"
BECKON_PLUGIN_PATH="$(dirname "$lib")" "$prefix/bin/beckon" inspect example.greeter | tee "$work/inspect.txt" ||
  fail "inspect example.greeter"
for want in "Plugin type   example.greeter" "prefix : string" "min_confidence : double" 'default: "OK,"' \
            "reads  intent" "beckon::msg::Intent" "writes reply" "std_msgs::msg::dds_::String_"; do
  grep -qF -- "$want" "$work/inspect.txt" || fail "inspect output lacks '$want'"
done
grep -qE 'default: 0\.5 +range: \[0(\.0*)?, 1(\.0*)?\]' "$work/inspect.txt" || fail "inspect output lacks min_confidence's range"
# Without the path it is not found, and the error says so.
if env -u BECKON_PLUGIN_PATH "$prefix/bin/beckon" inspect example.greeter 2> "$work/inspect.err"; then
  fail "example.greeter found without BECKON_PLUGIN_PATH"
fi
grep -q "unknown plugin type 'example.greeter'" "$work/inspect.err" || { cat "$work/inspect.err"; fail "unclear error"; }

step "a config using it validates with the installed beckon"
cat > "$work/greet.yaml" <<YAML
beckon: 1
name: greet
instances:
  - name: greeter
    plugin: example.greeter
    params: {prefix: "Sure,", min_confidence: 0.7}
YAML
BECKON_PLUGIN_PATH="$(dirname "$lib")" "$prefix/bin/beckon" validate "$work/greet.yaml" || fail "validate greet.yaml"
ok=1
echo "PASS"
