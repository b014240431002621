// axis_part: the example part. A waypoint planner at 20 Hz feeds, through a cross-loop
// mailbox, a 1 kHz servo group (trajectory, PID, simulated axis). See config/axis_part.yaml.
#include "mca/part_main.h"

int main(int argc, char** argv) { return mca::part_main(argc, argv, "axis_part", mca::beside_executable(MCA_DEFAULT_CONFIG)); }
