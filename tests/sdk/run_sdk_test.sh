#!/usr/bin/env bash
# Installs mcakit from the build tree into a temporary prefix, builds the out-of-tree module
# library of examples/out_of_tree_plugin with find_package(mcakit), and runs that example's
# config, which loads it through `plugins:`.
set -euo pipefail
build_dir="$1"; src_dir="$2"; sanitizer="${3:-}"
example="$src_dir/examples/out_of_tree_plugin"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
# The installed library must not know the tree it was built from. (Sanitizer builds carry
# their source file names in the instrumentation's metadata, so only plain builds can say.)
if [ -z "$sanitizer" ] && grep -aq "$src_dir" "$work/prefix/lib/libmcakit.so"; then
  echo "FAIL: the installed libmcakit.so contains the source path $src_dir"; exit 1
fi
cmake -S "$example" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON > "$work/cfg.log" 2>&1 || { cat "$work/cfg.log"; exit 1; }
cmake --build "$work/build" > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
# A pure-double plugin compiles and links against the framework alone: no OpenCV, yaml-cpp or Boost.
link_line="$(cat "$work"/build/CMakeFiles/example_plugin.dir/link.txt)"
compile_line="$(cat "$work/build/compile_commands.json")"
for dep in opencv yaml boost; do
  if grep -qi "$dep" <<<"$compile_line$link_line"; then
    echo "FAIL: the plugin's compile or link line names $dep:"; echo "$compile_line"; echo "$link_line"; exit 1
  fi
done
grep -q "libmcakit.so" <<<"$link_line" || { echo "FAIL: the plugin does not link libmcakit.so: $link_line"; exit 1; }
# The example's config, next to the plugin built above: its relative `plugins:` path
# (build/libexample_plugin.so) is taken against the config's directory.
cp "$example/part.yaml" "$work/part.yaml"
"$work/prefix/bin/mca" modules --plugin "$work/build/libexample_plugin.so" example.Scale | tee "$work/modules.txt"
grep -q "param factor: double = 2 (runtime) - gain" "$work/modules.txt" || { echo "FAIL: mca modules does not list the plugin type"; exit 1; }
"$work/prefix/bin/mca" run "$work/part.yaml" --sim-clock --duration 1s | tee "$work/run.txt"
grep -q "g.scale: plugin ran 100 times, y = 4.5" "$work/run.txt" || { echo "FAIL: plugin output missing"; exit 1; }
echo "sdk test passed"
