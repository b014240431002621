// Modules written in Python (py_module.h).
#include "py_module.h"

#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include "mca/registry.h"

namespace mca::py {

namespace {

struct ParamSpec {
  std::string name, unit, description;
  pyb::object value;  // the default: bool, int, float or str
  std::optional<double> min, max;
  bool runtime = false;
};

struct Spec {
  std::string type_name;
  pyb::object cls;
  std::vector<ElementSpec> vectors[kVectorKinds];
  std::vector<ParamSpec> params;
};

// type name -> its current description; a test may describe a type again (the newest wins).
std::map<std::string, std::shared_ptr<const Spec>>& specs() {
  static auto* m = new std::map<std::string, std::shared_ptr<const Spec>>;  // outlives the interpreter's teardown
  return *m;
}

std::unique_ptr<ParameterBase> make_parameter(Module* owner, const ParamSpec& p) {
  ParamInfo info;
  info.unit(p.unit).describe(p.description).runtime(p.runtime);
  if (p.min) info.min(*p.min);
  if (p.max) info.max(*p.max);
  if (pyb::isinstance<pyb::bool_>(p.value)) return std::make_unique<Parameter<bool>>(owner, p.name, p.value.cast<bool>(), info);
  if (pyb::isinstance<pyb::int_>(p.value)) return std::make_unique<Parameter<int>>(owner, p.name, p.value.cast<int>(), info);
  if (pyb::isinstance<pyb::float_>(p.value)) return std::make_unique<Parameter<double>>(owner, p.name, p.value.cast<double>(), info);
  if (pyb::isinstance<pyb::str>(p.value))
    return std::make_unique<Parameter<std::string>>(owner, p.name, p.value.cast<std::string>(), info);
  throw std::invalid_argument("parameter '" + p.name + "': the default must be a bool, int, float or str");
}

// A data vector as a Python module sees it: by element name or index.
struct VectorView {
  DataVector* v;
  size_t index(const pyb::object& key) const {
    if (pyb::isinstance<pyb::str>(key)) {
      const std::string name = key.cast<std::string>();
      if (auto i = v->find(name)) return *i;
      throw pyb::key_error(unknown_message("element", name, "", v->names()));
    }
    const long i = key.cast<long>();
    if (i < 0 || size_t(i) >= v->size()) throw pyb::index_error("element index " + std::to_string(i) + " out of range");
    return size_t(i);
  }
};

class PyModule : public Module {
 public:
  explicit PyModule(std::shared_ptr<const Spec> s) : spec_(std::move(s)) {
    for (int k = 0; k < kVectorKinds; ++k)
      if (!spec_->vectors[k].empty()) declare(VectorKind(k), spec_->vectors[k]);
    for (const auto& p : spec_->params) params_.push_back(make_parameter(this, p));
  }
  ~PyModule() override {
    pyb::gil_scoped_acquire gil;
    obj_ = pyb::object();
  }
  void configure() override {
    pyb::gil_scoped_acquire gil;
    obj_ = spec_->cls();
    obj_.attr("_attach")(pyb::cast(this, pyb::return_value_policy::reference));
    has_sense_ = !obj_.attr("sense").is_none();
    has_control_ = !obj_.attr("control").is_none();
    call("configure");
  }
  void start() override { call("start"); }
  void stop() override { call("stop"); }
  void sense() override {
    if (has_sense_) hook("sense");
  }
  void control() override {
    if (has_control_) hook("control");
  }
  pyb::object parameter(const std::string& name) const {
    ParameterBase* p = find_parameter(name);
    if (!p) throw pyb::key_error(unknown_message("parameter", name, " of " + path(), parameter_names()));
    switch (p->kind()) {
      case ParamKind::kBool: return pyb::bool_(static_cast<Parameter<bool>*>(p)->get());
      case ParamKind::kInt: return pyb::int_(static_cast<Parameter<int>*>(p)->get());
      case ParamKind::kDouble: return pyb::float_(static_cast<Parameter<double>*>(p)->get());
      default: return pyb::str(p->value_text());
    }
  }

 private:
  void call(const char* name) {
    pyb::gil_scoped_acquire gil;
    if (!obj_ || !pyb::hasattr(obj_, name) || obj_.attr(name).is_none()) return;
    try {
      obj_.attr(name)();
    } catch (pyb::error_already_set& e) {  // its type and message, without the traceback
      const std::string type = pyb::str(e.type().attr("__name__")), text = pyb::str(e.value());
      throw std::runtime_error(std::string("Python ") + name + "(): " + type + ": " + text);
    }
  }
  void hook(const char* name) {
    if (!simulated_clock())
      throw std::runtime_error("a Python module runs on the simulated clock only; load the part with sim_clock=True");
    call(name);
  }

  std::shared_ptr<const Spec> spec_;
  std::vector<std::unique_ptr<ParameterBase>> params_;
  pyb::object obj_;
  bool has_sense_ = false, has_control_ = false;
};

std::vector<ElementSpec> element_specs(const pyb::handle& list) {
  std::vector<ElementSpec> out;
  for (const auto& item : list) {
    auto t = item.cast<pyb::tuple>();
    out.push_back(ElementSpec{t[0].cast<std::string>(), t[1].cast<std::string>(), t[2].cast<double>(), t[3].cast<std::string>()});
  }
  return out;
}

}  // namespace

void register_python_module(const std::string& type_name, pyb::object cls, const pyb::dict& vectors, const pyb::list& params) {
  auto spec = std::make_shared<Spec>();
  spec->type_name = type_name;
  spec->cls = std::move(cls);
  for (int k = 0; k < kVectorKinds; ++k) {
    const char* key = to_string(VectorKind(k));
    if (vectors.contains(key)) spec->vectors[k] = element_specs(vectors[key]);
  }
  for (const auto& item : params) {
    auto t = item.cast<pyb::tuple>();
    ParamSpec p;
    p.name = t[0].cast<std::string>();
    p.value = pyb::reinterpret_borrow<pyb::object>(t[1]);
    p.unit = t[2].cast<std::string>();
    if (!t[3].is_none()) p.min = t[3].cast<double>();
    if (!t[4].is_none()) p.max = t[4].cast<double>();
    p.runtime = t[5].cast<bool>();
    p.description = t[6].cast<std::string>();
    spec->params.push_back(std::move(p));
  }
  auto& all = specs();
  const bool known = all.count(type_name) > 0;
  if (!known && Registry::instance().find_module(type_name))
    throw std::invalid_argument("module type '" + type_name + "' exists already (a C++ module); choose another name");
  all[type_name] = spec;
  if (known) return;
  Registry::instance().add_module(ModuleType{type_name, "Python module " + pyb::str(spec->cls).cast<std::string>(),
                                             [type_name]() -> std::unique_ptr<Module> {
                                               return std::make_unique<PyModule>(specs().at(type_name));
                                             },
                                             "python"});
}

bool is_python_module(const Module& m) { return dynamic_cast<const PyModule*>(&m) != nullptr; }

void bind_module_handle(pyb::module_& m) {
  pyb::class_<VectorView>(m, "ModuleVector", "A data vector of a Python module: v['name'] or v[i], read and write.")
      .def("__getitem__", [](const VectorView& s, const pyb::object& k) { return s.v->get(s.index(k)); })
      .def("__setitem__", [](VectorView& s, const pyb::object& k, double x) { s.v->set(s.index(k), x); })
      .def("__len__", [](const VectorView& s) { return s.v->size(); })
      .def_property_readonly("names", [](const VectorView& s) {
        std::vector<std::string> n;
        for (const auto& e : s.v->elements()) n.push_back(e.name);
        return n;
      });
  pyb::class_<PyModule>(m, "_ModuleHandle")
      .def("vector", [](PyModule& p, const std::string& kind) {
        auto k = parse_vector_kind(kind);
        if (!k) throw pyb::value_error("vector kind '" + kind + "': known: si, so, ci, co");
        return VectorView{&p.vec(*k)};
      }, pyb::keep_alive<0, 1>())
      .def("parameter", &PyModule::parameter)
      .def_property_readonly("path", [](const PyModule& p) { return p.path(); })
      .def_property_readonly("now", [](const PyModule& p) { return to_seconds(p.now()); })
      .def_property_readonly("cycle", [](const PyModule& p) { return p.cycle(); })
      .def_property_readonly("dt", [](const PyModule& p) { return p.dt(); });
}

}  // namespace mca::py
