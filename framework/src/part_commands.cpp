// Interaction with a built part from any thread: parameter changes and value writes
// (queued to the module's loop while running), element lookup and observers.
#include "mca/part.h"
#include "part_internal.h"

namespace mca {

using detail::describe;

const double* Part::element(const std::string& element_path) const {
  Endpoint ep = parse_endpoint(element_path, {});
  Module& m = detail::walk(const_cast<Group&>(root_), ep.path, {}, element_path);
  const DataVector& v = m.vec(ep.kind);
  std::string vname = m.path() + "." + to_string(ep.kind);
  auto idx = detail::select_elements(v, ep, vname, {});
  if (!ep.has_selection || idx.size() != 1)
    throw ConfigError("'" + element_path + "' must name exactly one element, like 'group.module.so.position'");
  return v.data() + idx[0];
}

Status Part::set_parameter(const std::string& path, const std::string& value) {
  std::vector<std::string> tok = detail::split_path(path);
  if (tok.size() < 2 || tok.front().empty())
    return Status::error("parameter path '" + path + "' must look like 'group.module.parameter'");
  const std::string pname = tok.back();
  tok.pop_back();
  Module* m = nullptr;
  try {
    m = &detail::walk(root_, tok, {}, path);
  } catch (const ConfigError& e) {
    return Status::error(e.message());
  }
  if (m == &root_)
    return Status::error("parameter path '" + path + "': the part has no parameters of its own; name a module");
  Result<ParameterBase*> found = detail::lookup_parameter(*m, pname);
  if (!found) return found.status();
  ParameterBase* p = *found;
  Result<ParamValue> parsed = p->parse(value);
  if (!parsed) return Status::error("parameter '" + p->name() + "' of " + describe(*m) + ": " + parsed.message());
  Command c;
  c.kind = Command::kParam;
  c.param = p;
  c.value = std::move(*parsed);
  if (!running_) {
    p->apply(c.value);
    return {};
  }
  if (!p->is_runtime())
    return Status::error("parameter '" + p->name() + "' of " + describe(*m) +
                         " is static: set it in the config or with --set before the part starts");
  Loop* l = loop_of(*m);
  if (!l || !l->commands().push(std::move(c)))
    return Status::error("the command queue of the module's loop is full; try again");
  return {};
}

Status Part::set_value(const std::string& element_path, double value) {
  try {
    Endpoint ep = parse_endpoint(element_path, {});
    Module& m = detail::walk(root_, ep.path, {}, element_path);
    DataVector& v = m.vec(ep.kind);
    auto idx = detail::select_elements(v, ep, m.path() + "." + to_string(ep.kind), {});
    if (!ep.has_selection || idx.size() != 1)
      return Status::error("'" + element_path + "' must name exactly one element");
    if (!running_) {
      v.set(idx[0], value);
      return {};
    }
    Command c;
    c.kind = Command::kValue;
    c.vec = &v;
    c.index = idx[0];
    c.number = value;
    Loop* l = loop_of(m);
    if (!l || !l->commands().push(std::move(c)))
      return Status::error("the command queue of the module's loop is full; try again");
    return {};
  } catch (const ConfigError& e) {
    return Status::error(e.message());
  }
}

Observer& Part::observe(const std::string& loop_name, const std::vector<std::string>& elements, size_t capacity) {
  Loop* l = loop(loop_name);
  if (!l) throw ConfigError(unknown_message("loop", loop_name, "", loop_names()));
  if (running_ && !sim_clock_) throw std::logic_error("add observers before the part starts");
  std::vector<Probe> probes;
  for (const auto& e : elements) {
    Endpoint ep = parse_endpoint(e, {});
    Module& m = detail::walk(root_, ep.path, {}, e);
    if (loop_of(m) != l)
      throw ConfigError("element '" + e + "' belongs to loop '" + (loop_of(m) ? loop_of(m)->name() : "?") +
                        "', not '" + loop_name + "'");
    const DataVector& v = m.vec(ep.kind);
    auto idx = detail::select_elements(v, ep, m.path() + "." + to_string(ep.kind), {});
    if (!ep.has_selection || idx.size() != 1)
      throw ConfigError("'" + e + "' must name exactly one element, like 'group.module.so.position'");
    probes.push_back(Probe{e, &v, idx[0]});
  }
  auto obs = std::make_unique<Observer>(std::move(probes), capacity);
  Observer& o = *obs;
  add_tap(loop_name, std::move(obs));
  return o;
}

Tap& Part::add_tap(const std::string& loop_name, std::unique_ptr<Tap> tap) {
  Loop* l = loop(loop_name);
  if (!l) throw ConfigError(unknown_message("loop", loop_name, "", loop_names()));
  if (running_ && !sim_clock_) throw std::logic_error("add taps before the part starts");
  observers_.push_back(std::move(tap));
  l->add_observer(observers_.back().get());
  return *observers_.back();
}

}  // namespace mca
