// example_filter: runs filter.yaml (or the config given on the command line) with the
// command line every part shares: --sim-clock, --duration, --set, --trace, --help.
#include "mca/part_main.h"

int main(int argc, char** argv) { return mca::part_main(argc, argv, "example_filter", MCA_DEFAULT_CONFIG); }
