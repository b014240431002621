// example_blackboard: runs scan.yaml (or the config given) with the shared part command line.
#include "mca/part_main.h"

int main(int argc, char** argv) { return mca::part_main(argc, argv, "example_blackboard", MCA_DEFAULT_CONFIG); }
