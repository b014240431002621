// Registers the module type under its dotted name, once, at namespace scope: an executable
// that links this file knows `type: example.MovingAverage` in its configs.
#include "moving_average.h"

#include "mca/registry.h"

MCA_REGISTER_MODULE(example::MovingAverage, "example.MovingAverage", "mean of the last `window` samples of in")
