// Reading a part from Python: vectors as numpy arrays with names and units, blackboards as
// numpy arrays (images, doubles) or, for the other types, as their channel message (JSON
// text the package decodes), parameter values from Python values.
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "mca/part.h"

namespace mca::py {

namespace pyb = pybind11;

// (values: float64 array, names, units) of "g.m.so"; a selection "g.m.so[a, b]" gives those.
pyb::tuple vector_of(const Part& part, const std::string& path);
// An image board: an H x W (gray) or H x W x C uint8/uint16/float32 array; a doubles board: a
// float64 array; a board with a codec: (schema name, JSON text); None before the first write.
pyb::object blackboard_of(const Part& part, const std::string& name);
// A Python value as parameter text: True -> "true", 0.1 -> "0.1" (shortest exact form), str as is.
std::string parameter_text(const pyb::handle& value);

}  // namespace mca::py
