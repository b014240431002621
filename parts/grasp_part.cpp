// grasp_part: the grasping system of the paper in one process - stereo vision at about 30 Hz,
// tactile sensing, tactile-visual matching and grasp control at 200 Hz - on simulated
// sensors by default. See config/grasp_part.yaml.
#include "mca/part_main.h"

int main(int argc, char** argv) { return mca::part_main(argc, argv, "grasp_part", mca::beside_executable(MCA_DEFAULT_CONFIG)); }
