#!/usr/bin/env bash
# The SDK, as a user's project meets it:
# 1. installs mcakit into a temporary prefix; no installed file may name the source or the
#    build tree (plain builds: sanitizer builds carry source names in their binaries);
# 2. builds the out-of-tree module library of examples/out_of_tree_plugin against the install
#    (find_package(mcakit), no component: no OpenCV, yaml-cpp or Boost) and runs its config;
# 3. builds the out-of-tree part of tests/sdk/vision_part (mcakit::vision + mcakit::part_main)
#    against the build tree (-Dmcakit_DIR) and against the install, links it with --as-needed,
#    checks that libmcakit_vision stays a DT_NEEDED entry and runs it headless on its default
#    config, checking the features it measures;
# 4. runs the installed axis_part on its default config (found under share/mcakit).
set -euo pipefail
build_dir="$(cd "$1" && pwd)"; src_dir="$(cd "$2" && pwd)"; sanitizer="${3:-}"
example="$src_dir/examples/out_of_tree_plugin"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"

# 1. No installed file knows the trees it came from.
for tree in "$src_dir" "$build_dir"; do
  while IFS= read -r -d '' f; do
    if [ -n "$sanitizer" ] && head -c 4 "$f" | grep -q "ELF"; then continue; fi
    if grep -aqF "$tree" "$f"; then fail "the installed ${f#"$work/prefix/"} contains the path $tree"; fi
  done < <(find "$work/prefix" -type f -print0)
done
[ -f "$work/prefix/share/mcakit/config/axis_part.yaml" ] || fail "config/ is not installed under share/mcakit/config"
[ -f "$work/prefix/include/mca/part_main.h" ] || fail "mca/part_main.h is not installed"

# 2. The out-of-tree plugin against the install.
cmake -S "$example" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON > "$work/cfg.log" 2>&1 || { cat "$work/cfg.log"; exit 1; }
cmake --build "$work/build" > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
# A pure-double plugin compiles and links against the framework alone: no OpenCV, yaml-cpp or Boost,
# and find_package(mcakit) without components does not look for them.
link_line="$(cat "$work"/build/CMakeFiles/example_plugin.dir/link.txt)"
compile_line="$(cat "$work/build/compile_commands.json")"
for dep in opencv yaml boost; do
  if grep -qi "$dep" <<<"$compile_line$link_line"; then
    echo "FAIL: the plugin's compile or link line names $dep:"; echo "$compile_line"; echo "$link_line"; exit 1
  fi
done
if grep -E "^(OpenCV|Eigen3)_DIR:" "$work/build/CMakeCache.txt"; then fail "find_package(mcakit) looked for OpenCV or Eigen"; fi
grep -q "libmcakit.so" <<<"$link_line" || fail "the plugin does not link libmcakit.so: $link_line"
# The example's config, next to the plugin built above: its relative `plugins:` path
# (build/libexample_plugin.so) is taken against the config's directory.
cp "$example/part.yaml" "$work/part.yaml"
"$work/prefix/bin/mca" modules --plugin "$work/build/libexample_plugin.so" example.Scale | tee "$work/modules.txt"
grep -q "param factor: double = 2 (runtime) - gain" "$work/modules.txt" || fail "mca modules does not list the plugin type"
"$work/prefix/bin/mca" run "$work/part.yaml" --sim-clock --duration 1s | tee "$work/run.txt"
grep -q "g.scale: plugin ran 100 times, y = 4.5" "$work/run.txt" || fail "plugin output missing"
# The installed mca lists a type of every module library.
"$work/prefix/bin/mca" modules > "$work/all_modules.txt"
for t in control.Pid vision.ObjectFeatures tactile.Features grasp.Controller sim.Axis1D replay.Mcap gripper.Wsg50; do
  grep -q "^$t\b" "$work/all_modules.txt" || fail "the installed mca modules does not list $t"
done

# 3. The out-of-tree vision part, against the build tree and against the install.
part_src="$src_dir/tests/sdk/vision_part"
# An executable of a sanitizer build's libraries is built with the same sanitizer (its runtime
# must come first); a plugin needs nothing, the sanitized mca loads it.
san_flags=""
case "$sanitizer" in
  address) san_flags="-fsanitize=address,undefined" ;;
  thread) san_flags="-fsanitize=thread" ;;
esac
check_part() {  # name, then cmake's arguments that find mcakit
  local name="$1"; shift
  local b="$work/part-$name"
  cmake -S "$part_src" -B "$b" "$@" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="$san_flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-Wl,--as-needed $san_flags" \
    > "$b.cfg.log" 2>&1 || { cat "$b.cfg.log"; fail "configuring the vision part against the $name"; }
  cmake --build "$b" > "$b.build.log" 2>&1 || { cat "$b.build.log"; fail "building the vision part against the $name"; }
  readelf -d "$b/sdk_vision_part" | grep -q "NEEDED.*libmcakit_vision\.so" \
    || { readelf -d "$b/sdk_vision_part"; fail "libmcakit_vision.so is not a DT_NEEDED entry of the part ($name)"; }
  (cd "$work" && "$b/sdk_vision_part" --sim-clock --duration 1s) | tee "$b.run.txt"
  # A 40x30 rectangle at (100, 50): its centre is (119.5, 64.5); 1200 pixels, 1131 within
  # the polygon through the border pixels' centres.
  awk '/^g\.report: found/ { gsub(",", ""); ok = ($3 == 1 && $5 > 119 && $5 < 120 && $6 > 64 && $6 < 65 && $8 >= 1131 && $8 <= 1200) }
       END { exit ok ? 0 : 1 }' "$b.run.txt" || fail "the vision part ($name) did not measure the rectangle"
}
check_part build-tree -Dmcakit_DIR="$build_dir"
check_part install -DCMAKE_PREFIX_PATH="$work/prefix"
grep -q "$build_dir" "$work/part-install/CMakeCache.txt" && fail "the part built against the install found the build tree"

# 4. The installed axis_part on its default config, from another directory.
(cd "$work" && "$work/prefix/bin/axis_part" --help) | grep -qF "(default: $work/prefix/share/mcakit/config/axis_part.yaml)" \
  || fail "the installed axis_part does not default to share/mcakit/config/axis_part.yaml"
(cd / && "$work/prefix/bin/axis_part" --sim-clock --duration 1s) > "$work/axis.txt" || { cat "$work/axis.txt"; fail "the installed axis_part did not run"; }
echo "sdk test passed"
