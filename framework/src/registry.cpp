#include "mca/registry.h"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "mca/group.h"
#include "mca/paths.h"

namespace mca {

Registry& Registry::instance() {
  static Registry r;
  return r;
}

void Registry::add_module(ModuleType t) {
  for (auto& m : modules_)
    if (m.name == t.name) {
      conflicts_.push_back("module type '" + t.name + "' is registered twice: by " + m.library + " and by " + t.library +
                           "; rename one of them (type names are global)");
      return;  // the first registration stays
    }
  modules_.push_back(std::move(t));
}

void Registry::add_blackboard(BlackboardType t) {
  for (auto& b : blackboards_)
    if (b.name == t.name) {
      conflicts_.push_back("blackboard type '" + t.name + "' is registered twice (" + b.description + " / " +
                           t.description + "); rename one of them");
      return;
    }
  blackboards_.push_back(std::move(t));
}

void Registry::add_section(ConfigSection s) {
  for (auto& o : sections_)
    if (o->key == s.key) {
      conflicts_.push_back("config section '" + s.key + "' is registered twice: by " + o->library + " and by " +
                           s.library + "; a top-level key has one parser");
      return;
    }
  sections_.push_back(std::make_unique<ConfigSection>(std::move(s)));
}

const ConfigSection* Registry::find_section(const std::string& key) const {
  for (const auto& s : sections_)
    if (s->key == key) return s.get();
  return nullptr;
}

std::vector<const ConfigSection*> Registry::sections() const {
  std::vector<const ConfigSection*> v;
  for (const auto& s : sections_) v.push_back(s.get());
  std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->key < b->key; });
  return v;
}

void register_config_section(ConfigSection section) { Registry::instance().add_section(std::move(section)); }
const ConfigSection* find_config_section(const std::string& key) { return Registry::instance().find_section(key); }
std::vector<const ConfigSection*> config_sections() { return Registry::instance().sections(); }

std::unique_ptr<Module> Registry::create(const ModuleType& t, const std::string& label, const SourceLocation& where) const {
  try {
    std::unique_ptr<Module> m = t.make();
    if (!m) throw std::runtime_error("the factory returned no module");
    return m;
  } catch (const ConfigError& e) {
    throw ConfigError(where, "module '" + label + "' (" + t.name + "): " + e.message());
  } catch (const std::exception& e) {
    throw ConfigError(where, "module '" + label + "' (" + t.name + "): its constructor failed: " + e.what());
  } catch (...) {
    throw ConfigError(where, "module '" + label + "' (" + t.name + "): its constructor threw an unknown exception");
  }
}

const ModuleType* Registry::find_module(const std::string& name) const {
  for (const auto& m : modules_)
    if (m.name == name) return &m;
  return nullptr;
}

const BlackboardType* Registry::find_blackboard(const std::string& name) const {
  for (const auto& b : blackboards_)
    if (b.name == name) return &b;
  return nullptr;
}

const BlackboardType* Registry::find_blackboard(std::type_index t) const {
  for (const auto& b : blackboards_)
    if (b.type == t) return &b;
  return nullptr;
}

std::vector<const ModuleType*> Registry::modules() const {
  std::vector<const ModuleType*> v;
  for (const auto& m : modules_) v.push_back(&m);
  std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->name < b->name; });
  return v;
}

std::vector<const BlackboardType*> Registry::blackboards() const {
  std::vector<const BlackboardType*> v;
  for (const auto& b : blackboards_) v.push_back(&b);
  std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->name < b->name; });
  return v;
}

std::string Registry::module_names() const {
  std::vector<std::string> n;
  for (auto* m : modules()) n.push_back(m->name);
  return n.empty() ? "(none registered)" : join(n);
}

std::string Registry::blackboard_names() const {
  std::vector<std::string> n;
  for (auto* b : blackboards()) n.push_back(b->name);
  return n.empty() ? "(none registered)" : join(n);
}

std::string Registry::type_label(std::type_index t) const {
  if (auto* b = find_blackboard(t)) return b->name;
  return demangle(t.name());
}

void load_plugin(const std::string& path_in) {
  // dlopen searches LD_LIBRARY_PATH and the system directories for a name without '/': a
  // plugin is a file, so the name is taken against the current directory, as an absolute path.
  const std::string path = path_in.find('/') == std::string::npos ? resolve_relative(path_in, "") : path_in;
  if (path.empty()) throw std::runtime_error("a plugin needs a path, got an empty one");
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::path(path), ec))
    throw std::runtime_error("plugin '" + path + "' " + (ec ? "cannot be opened: " + ec.message() : "does not exist"));
  const size_t conflicts_before = Registry::instance().conflicts().size();
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
  if (!h) {
    const char* e = dlerror();
    throw std::runtime_error("cannot load plugin '" + path + "': " + (e ? e : "unknown dlopen error"));
  }
  // The handle is kept open for the life of the process: registered factories point into it.
  const auto& c = Registry::instance().conflicts();
  if (c.size() > conflicts_before)
    throw std::runtime_error("plugin '" + path + "': " + join(std::vector<std::string>(c.begin() + long(conflicts_before), c.end()), "; "));
}

namespace detail {
std::string library_of(const void* address) {
  Dl_info info;
  if (dladdr(address, &info) && info.dli_fname && *info.dli_fname) return info.dli_fname;
  return "(unknown library)";
}

ModuleRegistrar::ModuleRegistrar(const char* name, const char* description,
                                 std::function<std::unique_ptr<Module>()> make) {
  Registry::instance().add_module(ModuleType{name, description, std::move(make), library_of(this)});
}
BlackboardRegistrar::BlackboardRegistrar(BlackboardType t) {
  t.library = library_of(this);
  Registry::instance().add_blackboard(std::move(t));
}
}  // namespace detail

}  // namespace mca
