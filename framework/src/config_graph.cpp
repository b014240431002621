// The part's graph from its config: loops, blackboards, groups with their modules and
// edges, part-level parameters (config_loader.h GraphReader).
#include <limits>
#include <unordered_map>

#include "config_loader.h"
#include "mca/on_demand.h"
#include "mca/paths.h"
#include "part_internal.h"

namespace mca::config_detail {

namespace {
// Whether type `type` is registered, after loading the on-demand library that lists it
// (mca/on_demand.h) when the part uses the global registry, where libraries register.
bool find_loading(const Part& part, const std::string& type, bool blackboard, const SourceLocation& where) {
  const Registry& r = part.registry();
  auto known = [&] { return blackboard ? r.find_blackboard(type) != nullptr : r.find_module(type) != nullptr; };
  if (known()) return true;
  if (&r != &Registry::instance()) return false;
  try {
    load_on_demand(type, blackboard);
  } catch (const std::exception& e) {
    throw ConfigError(where, std::string("loading the library of type '") + type + "' failed: " + e.what());
  }
  return known();
}
}  // namespace

LoopConfig GraphReader::loop_config(const std::string& file, const YAML::Node& n, const std::string& name) {
  LoopConfig c;
  c.where = at(file, n);
  expect_map(file, n, "loop '" + name + "'");
  check_keys(file, n, {"period", "priority", "cpu", "max_consecutive_overruns", "timing"}, "loop '" + name + "'");
  if (!n["period"]) throw ConfigError(c.where, "loop '" + name + "' needs a 'period', e.g. 'period: 5ms'");
  try {
    c.period = parse_duration(scalar(file, n["period"], "a period"));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(at(file, n["period"]), "loop '" + name + "' period: " + e.what());
  }
  if (c.period > kMaxLoopPeriod)
    throw ConfigError(at(file, n["period"]), "loop '" + name + "' period " + format_duration(c.period) +
                                                 " is too large (at most 1 h)");
  // Integers are range-checked before they become an int: 4294967306 is too large, not 10.
  auto integer = [&](const char* key, int& out, long long lo, long long hi, const char* meaning) {
    if (YAML::Node v = n[key]) {
      Result<ParamValue> pv = parse_param_text(ParamKind::kInt, scalar(file, v, key));
      if (!pv) throw ConfigError(at(file, v), std::string("loop '") + name + "' " + key + ": " + pv.message());
      if (pv->i < lo || pv->i > hi)
        throw ConfigError(at(file, v), std::string("loop '") + name + "' " + key + " " + std::to_string(pv->i) + " is too " +
                                           (pv->i < lo ? "small" : "large") + " (" + std::to_string(lo) + ".." +
                                           std::to_string(hi) + meaning + ")");
      out = int(pv->i);
    }
  };
  integer("priority", c.priority, 0, 99, ": 0 = normal scheduling, 1..99 = SCHED_FIFO");
  integer("cpu", c.cpu, -1, 4095, ": a CPU number, -1 = any");
  integer("max_consecutive_overruns", c.max_consecutive_overruns, 0, std::numeric_limits<int>::max(),
          ": 0 = never fault");
  if (YAML::Node t = n["timing"]) {
    std::string s = scalar(file, t, "timing");
    if (s == "off") c.timing = HookTiming::kOff;
    else if (s == "sampled") c.timing = HookTiming::kSampled;
    else if (s == "all") c.timing = HookTiming::kAll;
    else throw ConfigError(at(file, t), "loop '" + name + "' timing must be one of: off, sampled, all; got '" + s + "'");
  }
  return c;
}

std::vector<ElementSpec> GraphReader::interface(const std::string& file, const YAML::Node& n, const std::string& what) {
  if (!n.IsSequence()) throw ConfigError(at(file, n), what + " must be a list of element names, got " + kind_of(n));
  if (n.size() > kMaxInterfaceElements)
    throw ConfigError(at(file, n), what + " has " + std::to_string(n.size()) + " elements; at most " +
                                       std::to_string(kMaxInterfaceElements) + " (too large)");
  std::vector<ElementSpec> out;
  std::unordered_map<std::string, SourceLocation> seen;
  for (const auto& e : n) {
    ElementSpec s;
    if (e.IsScalar()) {
      s.name = e.Scalar();
    } else if (e.IsMap()) {
      check_keys(file, e, {"name", "unit", "default", "description"}, "an element of " + what);
      if (!e["name"]) throw ConfigError(at(file, e), "an element of " + what + " needs a 'name'");
      s.name = scalar(file, e["name"], "name");
      if (e["unit"]) s.unit = scalar(file, e["unit"], "unit");
      if (e["description"]) s.description = scalar(file, e["description"], "description");
      if (e["default"]) {
        Result<ParamValue> pv = parse_param_text(ParamKind::kDouble, scalar(file, e["default"], "default"));
        if (!pv) throw ConfigError(at(file, e["default"]), "default of '" + s.name + "': " + pv.message());
        s.default_value = pv->d;
      }
    } else {
      throw ConfigError(at(file, e), "an element of " + what + " must be a name or {name: ..., unit: ...}");
    }
    auto ins = seen.emplace(s.name, at(file, e));
    if (!ins.second)
      throw ConfigError(at(file, e), "duplicate element '" + s.name + "' in " + what + " (first at " +
                                         ins.first->second.str() + ")");
    check_name(s.name, "element", at(file, e));
    out.push_back(s);
  }
  return out;
}

void GraphReader::edges(const std::string& file, const YAML::Node& n, Group& g, const std::string& what) {
  if (!n.IsSequence()) throw ConfigError(at(file, n), "'edges' of " + what + " must be a list, got " + kind_of(n));
  for (const auto& e : n) {
    EdgeSpec spec;
    spec.where = at(file, e);
    if (++edge_count > kMaxEdges)
      throw ConfigError(spec.where, "too many edges: a part has at most " + std::to_string(kMaxEdges));
    if (e.IsScalar()) {
      std::string s = e.Scalar();
      size_t arrow = s.find("->");
      if (arrow == std::string::npos)
        throw ConfigError(spec.where, "edge '" + s + "' must be 'from -> to' or {from: ..., to: ...}");
      auto trim = [](std::string t) {
        size_t a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
        return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
      };
      spec.from = trim(s.substr(0, arrow));
      spec.to = trim(s.substr(arrow + 2));
    } else if (e.IsMap()) {
      check_keys(file, e, {"from", "to", "map", "match"}, "an edge");
      if (!e["from"] || !e["to"]) throw ConfigError(spec.where, "an edge needs both 'from' and 'to'");
      spec.from = scalar(file, e["from"], "from");
      spec.to = scalar(file, e["to"], "to");
      if (YAML::Node m = e["map"]) {
        expect_map(file, m, "'map' (from-element: to-element)");
        for (auto it = m.begin(); it != m.end(); ++it)
          spec.map.emplace_back(it->first.Scalar(), scalar(file, it->second, "a map target"));
      }
      if (YAML::Node m = e["match"]) {
        std::string s = scalar(file, m, "match");
        if (s != "names") throw ConfigError(at(file, m), "'match' must be 'names', got '" + s + "'");
        spec.match_names = true;
      }
    } else {
      throw ConfigError(spec.where, "an edge must be 'from -> to' or {from: ..., to: ...}, got " + kind_of(e));
    }
    parse_endpoint(spec.from, spec.where);  // syntax errors now, at the right line
    parse_endpoint(spec.to, spec.where);
    g.connect(std::move(spec));
  }
}

void GraphReader::group_body(Part& part, const std::string& file, const YAML::Node& n, Group& g) {
  const std::string what = "group '" + g.path() + "'";
  for (int k = 0; k < kVectorKinds; ++k) {
    const char* key = to_string(VectorKind(k));
    if (YAML::Node v = n[key]) g.declare_interface(VectorKind(k), interface(file, v, std::string(key) + " of " + what));
  }
  if (YAML::Node mods = n["modules"]) {
    expect_map(file, mods, "'modules' of " + what);
    for (auto it = mods.begin(); it != mods.end(); ++it) {
      std::string name = it->first.Scalar();
      const YAML::Node m = it->second;  // a copy: the iterator value is a temporary
      SourceLocation w = at(file, it->first);
      if (++modules > kMaxModules)
        throw ConfigError(w, "too many modules: a part has at most " + std::to_string(kMaxModules) + " (groups counted)");
      if (m.IsMap() && m["modules"] && !m["type"]) {
        check_keys(file, m, {"modules", "edges", "si", "so", "ci", "co"}, "nested group '" + name + "'");
        Group& sub = g.add_group(name, w);
        group_body(part, file, m, sub);
        continue;
      }
      if (!m.IsMap())
        throw ConfigError(w, "module '" + name + "' must be a mapping like {type: sim.Axis1D, params: {...}}, got " + kind_of(m));
      check_keys(file, m, {"type", "params", "blackboards"}, "module '" + name + "'");
      if (!m["type"]) throw ConfigError(w, "module '" + name + "' needs a 'type' (or 'modules:' for a nested group)");
      std::string type = scalar(file, m["type"], "type");
      const ModuleType* t = find_loading(part, type, false, at(file, m["type"])) ? part.registry().find_module(type) : nullptr;
      if (!t)
        throw ConfigError(at(file, m["type"]), unknown_message("module type", type, " for module '" + name + "'",
                                                               part.registry().module_names()) +
                                                   " (out-of-tree types load with 'plugins:')");
      const std::string label = g.path().empty() ? name : g.path() + "." + name;
      Module& mod = g.add(name, part.registry().create(*t, label, w), type, w);
      if (YAML::Node params = m["params"]) {
        expect_map(file, params, "'params' of module '" + name + "'");
        for (auto p = params.begin(); p != params.end(); ++p) {
          const std::string pname = p->first.Scalar();
          if (Result<ParameterBase*> found = detail::lookup_parameter(mod, pname); !found)
            throw ConfigError(at(file, p->first), found.message());
          detail::set_parameter_text(mod, pname, scalar(file, p->second, "parameter '" + pname + "'"),
                                     at(file, p->second), directory_of(file));
        }
      }
      if (YAML::Node bbs = m["blackboards"]) {
        expect_map(file, bbs, "'blackboards' of module '" + name + "'");
        for (auto b = bbs.begin(); b != bbs.end(); ++b)
          part.bind_blackboard(mod.path(), b->first.Scalar(), scalar(file, b->second, "a blackboard name"), at(file, b->second));
      }
    }
  }
  if (YAML::Node e = n["edges"]) edges(file, e, g, what);
}

void GraphReader::loops(Part& part, const Doc& d) {
  YAML::Node loops = d.root["loops"];
  if (!loops) return;
  expect_map(d.file, loops, "'loops'");
  for (auto it = loops.begin(); it != loops.end(); ++it) {
    std::string n = it->first.Scalar();
    LoopConfig c = loop_config(d.file, it->second, n);
    c.where = at(d.file, it->first);
    part.add_loop(n, c);
  }
}

void GraphReader::blackboard(Part& part, const std::string& file, const std::string& n, const SourceLocation& w,
                       const YAML::Node& b) {
  expect_map(file, b, "blackboard '" + n + "'");
  if (!b["type"]) throw ConfigError(w, "blackboard '" + n + "' needs a 'type'; known: " + part.registry().blackboard_names());
  std::string type = scalar(file, b["type"], "type");
  const BlackboardType* t = find_loading(part, type, true, at(file, b["type"])) ? part.registry().find_blackboard(type) : nullptr;
  if (!t)
    throw ConfigError(at(file, b["type"]), unknown_message("blackboard type", type, " for blackboard '" + n + "'",
                                                           part.registry().blackboard_names()));
  BlackboardOptions opts;
  opts.board_where = w;
  for (auto o = b.begin(); o != b.end(); ++o) {
    std::string k = o->first.Scalar();
    if (k == "type") continue;
    opts.values[k] = scalar(file, o->second, "blackboard option '" + k + "'");
    opts.where[k] = at(file, o->second);
  }
  std::unique_ptr<BlackboardBase> board = t->make(n, opts);
  board->where = w;
  board->set_type_name(type);
  part.add_blackboard(std::move(board));
}

void GraphReader::blackboards(Part& part, const Doc& d) {
  YAML::Node bbs = d.root["blackboards"];
  if (!bbs) return;
  expect_map(d.file, bbs, "'blackboards'");
  for (auto it = bbs.begin(); it != bbs.end(); ++it) {
    const YAML::Node b = it->second;  // a copy: the iterator value is a temporary
    blackboard(part, d.file, it->first.Scalar(), at(d.file, it->first), b);
  }
}

void GraphReader::groups(Part& part, const Doc& d) {
  YAML::Node groups = d.root["groups"];
  if (!groups) return;
  expect_map(d.file, groups, "'groups'");
  for (auto it = groups.begin(); it != groups.end(); ++it) {
    std::string n = it->first.Scalar();
    SourceLocation w = at(d.file, it->first);
    const YAML::Node g = it->second;  // a copy: the iterator value is a temporary
    expect_map(d.file, g, "group '" + n + "'");
    check_keys(d.file, g, {"loop", "modules", "edges", "si", "so", "ci", "co"}, "group '" + n + "'");
    std::string loop_name;
    if (YAML::Node l = g["loop"]) {
      loop_name = scalar(d.file, l, "loop");
      if (!part.loop(loop_name)) {
        std::vector<std::string> names;
        for (const auto& lp : part.loops()) names.push_back(lp->name());
        throw ConfigError(at(d.file, l), unknown_message("loop", loop_name, " for group '" + n + "'", join(names),
                                                         "(none: declare one under 'loops:')"));
      }
    } else if (part.loops().size() == 1) {
      loop_name = part.loops().front()->name();
    } else {
      throw ConfigError(w, "group '" + n + "' needs a 'loop' (the part has several loops)");
    }
    if (++modules > kMaxModules)
      throw ConfigError(w, "too many modules: a part has at most " + std::to_string(kMaxModules) + " (groups counted)");
    Group& grp = part.add_group(n, loop_name, w);
    group_body(part, d.file, g, grp);
  }
}

// Step: part-level parameter settings ("group.module.param": value), e.g. for included groups.
void GraphReader::part_params(Part& part, const Doc& d) {
  YAML::Node ps = d.root["params"];
  if (!ps) return;
  expect_map(d.file, ps, "'params' (group.module.param: value)");
  for (auto it = ps.begin(); it != ps.end(); ++it)
    part.set_initial_parameter(it->first.Scalar(), scalar(d.file, it->second, "a parameter value"),
                               at(d.file, it->second), directory_of(d.file));
}

}  // namespace mca::config_detail
