// The Python module mcakit._mcakit: the Part API for headless tests and experiments
// (python/mcakit/__init__.py adds the pure-Python parts: Module, Vector, Trace helpers).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "access.h"
#include "mca/error.h"
#include "mca/status.h"
#include "part_handle.h"
#include "py_module.h"

namespace pyb = pybind11;
using mca::py::PartHandle;
using mca::py::TraceData;

namespace {

struct ParameterErrorTag {};  // names the Python exception type ParameterError

void raise_refusal(const mca::Status& refused) {
  if (refused.ok()) return;
  PyErr_SetString(mca::py::exceptions().parameter_error.ptr(), refused.message().c_str());
  throw pyb::error_already_set();
}

pyb::array_t<double> as_array(const std::vector<double>& v) {
  pyb::array_t<double> out(pyb::ssize_t(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

void bind_part(pyb::module_& m) {
  pyb::class_<PartHandle>(m, "Part", "A loaded part (see mcakit.load). On the simulated clock it runs in the calling thread, deterministically.")
      .def(pyb::init<const std::string&, bool, const std::vector<std::string>&, const std::vector<std::string>&>(),
           pyb::arg("source"), pyb::arg("sim_clock") = true, pyb::arg("sets") = std::vector<std::string>{},
           pyb::arg("plugins") = std::vector<std::string>{})
      .def("start", &PartHandle::start, "Starts the part (run_* start it by themselves). Real clock: every loop in its thread.")
      .def("stop", &PartHandle::stop, "Stops the part: joins the loops, calls every module's stop().")
      .def("run_for", &PartHandle::run_for, pyb::arg("seconds"),
           "Runs all loops for `seconds` of virtual time (real clock: of wall time). Ctrl-C raises KeyboardInterrupt.")
      .def("run_cycles", &PartHandle::run_cycles, pyb::arg("n"), pyb::arg("loop") = "",
           "Simulated clock: runs until `loop` (default: the fastest) has done n more cycles, the others interleaved.")
      .def("run_until", &PartHandle::run_until, pyb::arg("predicate"), pyb::arg("timeout"), pyb::arg("loop") = "",
           "Simulated clock: one cycle of `loop` at a time until predicate(part) is true (returns True) or `timeout` "
           "seconds of virtual time passed (returns False).")
      .def("__getitem__", &PartHandle::get, pyb::arg("element"), "The value of one element, e.g. part['axis.servo.plant.so.position'].")
      .def("set_value", [](PartHandle& h, const std::string& path, double v) { raise_refusal(h.part().set_value(path, v)); },
           pyb::arg("element"), pyb::arg("value"), "Writes an input element (at the next cycle boundary while running).")
      .def("set_parameter", [](PartHandle& h, const std::string& path, const pyb::handle& v) {
             raise_refusal(h.part().set_parameter(path, mca::py::parameter_text(v)));
           }, pyb::arg("path"), pyb::arg("value"),
           "Sets 'group.module.param': before start at once; while running (runtime parameters only) at the next "
           "cycle edge. Raises ParameterError with the framework's reason when refused (bounds, static, unknown).")
      .def("_vector", [](PartHandle& h, const std::string& p) { return mca::py::vector_of(h.part(), p); })
      .def("_blackboard", [](PartHandle& h, const std::string& n) { return mca::py::blackboard_of(h.part(), n); })
      .def("_record", &PartHandle::record, pyb::arg("elements"), pyb::arg("capacity") = size_t(1) << 16)
      .def("summary", [](PartHandle& h) {
             std::ostringstream out;
             h.part().print_summary(out);
             return out.str();
           }, "Cycles, overruns, wake-up latency per loop; time and faults per module (as the command line prints it).")
      .def_property_readonly("time", [](PartHandle& h) { return mca::to_seconds(h.part().sim_now()); },
                             "Virtual time in seconds (simulated clock).")
      .def_property_readonly("running", [](PartHandle& h) { return h.part().running(); })
      .def_property_readonly("sim_clock", [](PartHandle& h) { return h.part().sim_clock(); })
      .def_property_readonly("name", [](PartHandle& h) { return h.part().name(); })
      .def_property_readonly("loops", [](PartHandle& h) {
             std::vector<std::string> n;
             for (const auto& l : h.part().loops()) n.push_back(l->name());
             return n;
           }, "Loop names.")
      .def_property_readonly("blackboards", [](PartHandle& h) {
             std::vector<std::string> n;
             for (const auto& [name, _] : h.part().blackboards()) n.push_back(name);
             return n;
           }, "Blackboard names.")
      .def("cycles", [](PartHandle& h, const std::string& loop) {
             mca::Loop* l = h.part().loop(loop);
             if (!l) throw pyb::key_error("unknown loop '" + loop + "'");
             return l->stats().cycles;
           }, pyb::arg("loop"), "Cycles the loop has run.");
}

void bind_trace(pyb::module_& m) {
  pyb::class_<TraceData, std::shared_ptr<TraceData>>(m, "_Trace")
      .def("drain", &TraceData::drain)
      .def_property_readonly("loop", [](const TraceData& t) { return t.loop; })
      .def_property_readonly("paths", [](const TraceData& t) { return t.paths; })
      .def_property_readonly("names", [](const TraceData& t) { return t.names; })
      .def_property_readonly("time", [](const TraceData& t) { return as_array(t.time); })
      .def_property_readonly("cycle", [](const TraceData& t) { return as_array(t.cycle); })
      .def_property_readonly("dropped", [](const TraceData& t) { return t.observer ? t.observer->dropped() : 0; })
      .def("column", [](const TraceData& t, const std::string& k) { return as_array(t.columns[t.column_of(k)]); })
      .def("to_mcap", &TraceData::to_mcap, pyb::arg("path"));
}

}  // namespace

PYBIND11_MODULE(_mcakit, m) {
  m.doc() = "mcakit's Part API (the binding; import mcakit)";
  auto& ex = mca::py::exceptions();
  ex.config_error = pyb::register_exception<mca::ConfigError>(m, "ConfigError");
  ex.parameter_error = pyb::exception<ParameterErrorTag>(m, "ParameterError", PyExc_ValueError);
  // The framework's std::logic_error says "not in this state" (run_cycles on the real clock, say).
  pyb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::out_of_range& e) {
      PyErr_SetString(PyExc_KeyError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::logic_error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
  bind_part(m);
  bind_trace(m);
  mca::py::bind_module_handle(m);
  m.def("_register_module", &mca::py::register_python_module);
  // The floors of the benchmark (tests/python/bench_python.py): the C++ call itself, and the
  // cheapest pybind11 call that returns a float.
  m.def("_cpp_run_cycles", [](PartHandle& h, uint64_t n) {
    h.start();
    pyb::gil_scoped_release release;
    h.part().run_cycles(n);
  });
  m.def("_bare_call", [](const std::string&) { return 0.0; });
}
