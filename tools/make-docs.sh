#!/usr/bin/env bash
# Remakes every picture of docs/images/ from its source and from the build tree:
#   the Graphviz diagrams (docs/images/*.dot), the grasp part's graph (mca graph), the overlay
#   and the tactile heat maps the grasp part writes, and the plot of its grasp error over time.
# Needs: the targets mca and grasp_part built in BUILD (default build/), and the Debian packages
#   graphviz (dot) and python3-matplotlib (which brings python3-pil); Debian's /usr/bin/python3.
# usage: tools/make-docs.sh [BUILD]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
images=docs/images
python=/usr/bin/python3

for exe in "$build/tools/mca" "$build/parts/grasp_part"; do
  [ -x "$exe" ] || { echo "make-docs: $exe is missing: cmake --build $build --target mca grasp_part" >&2; exit 1; }
done
command -v dot > /dev/null || { echo "make-docs: needs dot: apt-get install graphviz" >&2; exit 1; }
"$python" -c "import matplotlib, PIL" 2> /dev/null ||
  { echo "make-docs: needs $python with matplotlib: apt-get install python3-matplotlib" >&2; exit 1; }

# 1. The diagrams drawn by hand in DOT.
for src in "$images"/*.dot; do
  dot -Tsvg "$src" -o "${src%.dot}.svg"
  echo "make-docs: ${src%.dot}.svg"
done

# 2. The grasp part's graph as mca draws it.
"$build/tools/mca" graph config/grasp_part.yaml | dot -Tsvg -o "$images/grasp_part_graph.svg"
echo "make-docs: $images/grasp_part_graph.svg"

# 3. A run of the grasp part on the simulated clock, in a scratch directory (it writes
#    out/grasp_part/ where it runs), with a trace of the grasp error.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$PWD
(cd "$work" && "$root/$build/parts/grasp_part" "$root/config/grasp_part.yaml" --sim-clock --duration 3s \
   --trace grasp_trace.csv --probe hand.controller.so.grasp_error --probe hand.controller.so.state \
   --probe hand.gripper.so.true_error > part.txt 2>&1) || { cat "$work/part.txt" >&2; exit 1; }

# The overlay (both images side by side, 1280 x 480) cut to the objects in both images, and the
# heat maps of both pads; each kept under 200 kB as an indexed PNG.
"$python" - "$work/out/grasp_part" "$images" <<'EOF'
import os, sys
from PIL import Image
src, dst = sys.argv[1], sys.argv[2]
overlay = Image.open(os.path.join(src, "overlay_last.png")).convert("RGB")
box = (180, 130, 540, 330)                       # around the objects in the left image
w = overlay.width // 2
left = overlay.crop(box)
right = overlay.crop((box[0] + w, box[1], box[2] + w, box[3]))
both = Image.new("RGB", (left.width * 2 + 8, left.height), "white")
both.paste(left, (0, 0))
both.paste(right, (left.width + 8, 0))
pads = Image.open(os.path.join(src, "tactile_last.png")).convert("RGB")
for image, name in ((both, "overlay.png"), (pads, "tactile_pads.png")):
    out = os.path.join(dst, name)
    image.quantize(colors=128).save(out, optimize=True)
    size = os.path.getsize(out)
    if size > 200_000:
        sys.exit(f"make-docs: {out} is {size} bytes, more than 200 kB")
    print(f"make-docs: {out} ({size // 1000} kB)")
EOF

# 4. The grasp error over time, from the run's trace.
"$python" "$images/plot_grasp_error.py" "$work/grasp_trace.csv" "$images/grasp_error.svg"
echo "make-docs: $images/grasp_error.svg"

# 5. The Python sweep of injected errors (examples/python/plot_grasp.py), when the build has the
#    mcakit package (MCAKIT_PYTHON): docs/python.md shows its PNGs.
if [ -d "$build/python/mcakit" ]; then
  PYTHONPATH="$build/python" MPLBACKEND=Agg "$python" examples/python/plot_grasp.py --out "$work/plots" --errors 2,4,6 > /dev/null
  for f in grasp_error tactile_features heatmaps; do
    cp "$work/plots/$f.png" "$images/python_$f.png"
    echo "make-docs: $images/python_$f.png"
  done
fi
