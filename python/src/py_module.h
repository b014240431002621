// Modules written in Python (mcakit.Module subclasses): a C++ Module whose vectors and
// parameters are declared from the class's description and whose hooks call the Python
// object with the GIL held. Simulated clock only: on a real-clock loop sense() and control()
// refuse to run (a module fault naming the reason), and the binding refuses to start.
#pragma once
#include <pybind11/pybind11.h>

#include <string>

#include "mca/module.h"

namespace mca::py {

namespace pyb = pybind11;

// Registers (or re-describes) module type `type_name` made from Python class `cls`.
// `vectors`: {"si": [(name, unit, default, description), ...], ...}; `params`:
// [(name, default, unit, min, max, runtime, description), ...] with min/max None or numbers.
void register_python_module(const std::string& type_name, pyb::object cls, const pyb::dict& vectors,
                            const pyb::list& params);
bool is_python_module(const Module& m);
// The binding of the module handle a Python module sees as self._module (si/so/ci/co, params, time).
void bind_module_handle(pyb::module_& m);

}  // namespace mca::py
