// Name resolution inside a part: dotted paths, element selections, parameters.
#include <cctype>
#include <filesystem>
#include <limits>

#include "part_internal.h"

namespace mca::detail {

std::vector<std::string> split_path(std::string_view dotted) {
  std::vector<std::string> tok;
  size_t start = 0;
  for (;;) {
    size_t dot = dotted.find('.', start);
    tok.emplace_back(dotted.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (dot == std::string_view::npos) return tok;
    start = dot + 1;
  }
}

Module* find_path(const Group& from, const std::vector<std::string>& path) {
  const Module* cur = &from;
  for (const auto& tok : path) {
    auto* g = dynamic_cast<const Group*>(cur);
    if (!g) return nullptr;
    cur = g->child(tok);
    if (!cur) return nullptr;
  }
  return const_cast<Module*>(cur);
}

Module& walk(Group& from, const std::vector<std::string>& path, const SourceLocation& where, const std::string& text) {
  if (path.size() == 1 && path[0] == "self") return from;
  Module* cur = &from;
  for (const auto& tok : path) {
    auto* g = dynamic_cast<Group*>(cur);
    if (!g)
      throw ConfigError(where, "in '" + text + "': '" + cur->path() + "' is a module, not a group; it has no '" + tok + "' inside");
    Module* c = g->child(tok);
    if (!c)
      throw ConfigError(where, "in '" + text + "': " +
                                   unknown_message("module", tok,
                                                   g->path().empty() ? " in the part" : " in group '" + g->path() + "'",
                                                   g->child_names()));
    cur = c;
  }
  return *cur;
}

// A non-negative decimal index that fits the vector's index type; false for anything else.
static bool parse_index(const std::string& s, size_t& out) {
  if (s.empty() || s.size() > 9) return false;  // more than 10^9 elements is never a valid index
  size_t v = 0;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    v = v * 10 + size_t(c - '0');  // at most 9 digits: no overflow, no exception
  }
  out = v;
  return true;
}

std::vector<uint32_t> select_elements(const DataVector& v, const Endpoint& ep, const std::string& vec_name,
                                      const SourceLocation& where) {
  std::vector<uint32_t> idx;
  if (!ep.has_selection) {
    for (size_t i = 0; i < v.size(); ++i) idx.push_back(uint32_t(i));
    return idx;
  }
  auto all_digits = [](const std::string& s) {
    if (s.empty()) return false;
    for (char c : s)
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    return true;
  };
  const std::string sizes = " (size " + std::to_string(v.size()) + "; elements: " + v.names() + ")";
  for (const auto& item : ep.items) {
    size_t colon = item.find(':');
    if (colon != std::string::npos) {
      std::string a = item.substr(0, colon), b = item.substr(colon + 1);
      size_t lo = 0, hi = v.size();
      if ((!a.empty() && !all_digits(a)) || (!b.empty() && !all_digits(b)))
        throw ConfigError(where, "bad range '" + item + "' in '" + ep.text + "'; expected 'first:end' with indices (end excluded)");
      if ((!a.empty() && !parse_index(a, lo)) || (!b.empty() && !parse_index(b, hi)) || lo >= hi || hi > v.size())
        throw ConfigError(where, "range [" + item + "] is out of bounds for " + vec_name + sizes);
      for (size_t i = lo; i < hi; ++i) idx.push_back(uint32_t(i));
      continue;
    }
    if (all_digits(item)) {
      size_t i = 0;
      if (!parse_index(item, i) || i >= v.size())
        throw ConfigError(where, "index " + item + " is out of range for " + vec_name + sizes);
      idx.push_back(uint32_t(i));
      continue;
    }
    auto f = v.find(item);
    if (!f) throw ConfigError(where, unknown_message("element", item, " of " + vec_name, v.names()));
    idx.push_back(uint32_t(*f));
  }
  return idx;
}

uint32_t select_element(const DataVector& v, const std::string& item, const std::string& vec_name,
                        const SourceLocation& where) {
  Endpoint ep;
  ep.has_selection = true;
  ep.items = {item};
  ep.text = vec_name + "." + item;
  auto idx = select_elements(v, ep, vec_name, where);
  if (idx.size() != 1) throw ConfigError(where, "'" + item + "' of " + vec_name + " must name one element");
  return idx[0];
}

SourceLocation location_of(const Module& m) {
  const Group* g = m.parent();
  if (!g) return {};
  size_t i = g->index_of(m.name());
  return i < g->children().size() ? g->child_where(i) : SourceLocation{};
}

std::string describe(const Module& m) { return "module '" + m.path() + "' (" + m.type_name() + ")"; }

void visit(Module& m, const std::function<void(Module&)>& fn) {
  fn(m);
  if (auto* g = dynamic_cast<Group*>(&m))
    for (const auto& c : g->children()) visit(*c, fn);
}

Result<ParameterBase*> lookup_parameter(const Module& m, const std::string& name) {
  if (ParameterBase* p = m.find_parameter(name)) return p;
  return Status::error(unknown_message("parameter", name, " of " + describe(m), m.parameter_names()));
}

void set_parameter_text(Module& m, const std::string& name, const std::string& text, const SourceLocation& where,
                        const std::string& base_dir) {
  Result<ParameterBase*> p = lookup_parameter(m, name);
  if (!p) throw ConfigError(where, p.message());
  Status set = (*p)->set_text(text);
  if (!set) throw ConfigError(where, "parameter '" + name + "' of " + describe(m) + ": " + set.message());
  (*p)->set_base_dir(base_dir);
}

}  // namespace mca::detail
