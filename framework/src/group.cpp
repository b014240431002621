#include "mca/group.h"

#include <cxxabi.h>

#include <cctype>
#include <cstdlib>

#include "module_state.h"
#include "schedule.h"

namespace mca {

Group::Group() = default;
Group::~Group() = default;

// Only an opaque group is called (a loop unfolds a plain one): its children's own schedule.
void Group::sense() {
  if (schedule_) schedule_->run(true);
}

void Group::control() {
  if (schedule_) schedule_->run(false);
}

std::string demangle(const char* mangled) {
  int status = 0;
  char* s = abi::__cxa_demangle(mangled, nullptr, nullptr, &status);
  std::string out = (status == 0 && s) ? s : mangled;
  std::free(s);
  return out;
}

void check_name(const std::string& name, const std::string& what, const SourceLocation& where) {
  bool ok = !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) ok = false;
  if (!ok)
    throw ConfigError(where, what + " name '" + name +
                                 "' is not an identifier (letters, digits and '_', not starting with a digit)");
  if (name == "si" || name == "so" || name == "ci" || name == "co" || name == "self")
    throw ConfigError(where, what + " name '" + name + "' is reserved (si, so, ci, co and self name vectors)");
}

Module& Group::add(const std::string& name, std::unique_ptr<Module> m, const std::string& type_name,
                   const SourceLocation& where) {
  check_name(name, "module", where);
  auto found = index_.find(name);
  if (found != index_.end()) {
    const size_t i = found->second;
    throw ConfigError(where, "duplicate module name '" + name + "' in group '" +
                                 (path().empty() ? std::string("(part)") : path()) + "'" +
                                 (child_where_[i].known() ? " (first declared at " + child_where_[i].str() + ")" : ""));
  }
  std::string p = path().empty() ? name : path() + "." + name;
  detail::ModuleState::set_identity(*m, name, p, type_name, this);
  index_.emplace(name, children_.size());
  children_.push_back(std::move(m));
  child_where_.push_back(where);
  return *children_.back();
}

Group& Group::add_group(const std::string& name, const SourceLocation& where) {
  return static_cast<Group&>(add(name, std::make_unique<Group>(), "group", where));
}

Module* Group::child(std::string_view name) const {
  size_t i = index_of(name);
  return i < children_.size() ? children_[i].get() : nullptr;
}

size_t Group::index_of(std::string_view name) const {
  auto it = index_.find(std::string(name));
  return it == index_.end() ? children_.size() : it->second;
}

std::string Group::child_names() const {
  if (children_.empty()) return "(none: the group is empty)";
  std::string s;
  for (const auto& c : children_) s += (s.empty() ? "" : ", ") + c->name();
  return s;
}

}  // namespace mca
