// example_two_loops: runs two_loops.yaml (or the config given) with the shared part command line.
#include "mca/part_main.h"

int main(int argc, char** argv) { return mca::part_main(argc, argv, "example_two_loops", MCA_DEFAULT_CONFIG); }
