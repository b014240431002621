#!/usr/bin/env bash
# The core knows no protocol: no file under the given folders (framework/src and
# framework/include) names Foxglove, ROS 2 message packages, Cyclone, DDS or ROS as a word,
# in code or comments, any case. Prints each hit as file:line and exits 1 when there is one.
set -uo pipefail
[ $# -gt 0 ] || { echo "usage: $0 DIR..." >&2; exit 2; }
hits=$(grep -rniwE 'foxglove|sensor_msgs|std_msgs|cyclone|cyclonedds|dds|ros|ros2' "$@")
if [ -n "$hits" ]; then
  echo "protocol words in the core:"; echo "$hits"; exit 1
fi
echo "no protocol word in $(find "$@" -type f | wc -l) files of the core"
