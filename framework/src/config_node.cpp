// ConfigNode over yaml-cpp; the checked readers every config section shares.
#include "mca/config_node.h"

#include <algorithm>
#include <cmath>

#include "config_yaml.h"
#include "mca/parameter.h"
#include "mca/paths.h"

namespace mca {

SourceLocation yaml_location(const std::string& file, const YAML::Node& n) {
  YAML::Mark m = n.Mark();
  if (m.line < 0) return SourceLocation{file, 0, 0};
  return SourceLocation{file, m.line + 1, m.column + 1};
}

std::string yaml_kind(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    case YAML::NodeType::Null: return "nothing";
    default: return "an undefined value";
  }
}

ConfigNode ConfigNodeAccess::make(const std::string& file, const YAML::Node& n) {
  if (!n.IsDefined()) return ConfigNode();
  return ConfigNode(std::make_shared<const ConfigNode::Impl>(ConfigNode::Impl{file, n}));
}

const YAML::Node* ConfigNodeAccess::yaml(const ConfigNode& c) { return c.impl_ ? &c.impl_->node : nullptr; }

ConfigNode::ConfigNode() = default;
ConfigNode::~ConfigNode() = default;
ConfigNode::ConfigNode(const ConfigNode&) = default;
ConfigNode& ConfigNode::operator=(const ConfigNode&) = default;
ConfigNode::ConfigNode(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

ConfigNode::operator bool() const { return impl_ != nullptr; }
bool ConfigNode::is_map() const { return impl_ && impl_->node.IsMap(); }
bool ConfigNode::is_list() const { return impl_ && impl_->node.IsSequence(); }
bool ConfigNode::is_scalar() const { return impl_ && impl_->node.IsScalar(); }
bool ConfigNode::is_null() const { return impl_ && impl_->node.IsNull(); }

const std::string& ConfigNode::file() const {
  static const std::string none;
  return impl_ ? impl_->file : none;
}

SourceLocation ConfigNode::where() const { return impl_ ? yaml_location(impl_->file, impl_->node) : SourceLocation{}; }
std::string ConfigNode::kind() const { return impl_ ? yaml_kind(impl_->node) : "nothing"; }

ConfigNode ConfigNode::operator[](const std::string& key) const {
  if (!is_map()) return ConfigNode();
  const YAML::Node& n = impl_->node;
  return ConfigNodeAccess::make(impl_->file, n[key]);
}

std::vector<ConfigNode::Entry> ConfigNode::entries() const {
  std::vector<Entry> out;
  if (!is_map()) return out;
  const YAML::Node& n = impl_->node;
  for (auto it = n.begin(); it != n.end(); ++it)
    out.push_back(Entry{it->first.Scalar(), yaml_location(impl_->file, it->first),
                        ConfigNodeAccess::make(impl_->file, it->second)});
  return out;
}

std::vector<ConfigNode> ConfigNode::items() const {
  std::vector<ConfigNode> out;
  if (!impl_) return out;
  if (!impl_->node.IsSequence()) return {*this};
  for (const auto& i : impl_->node) out.push_back(ConfigNodeAccess::make(impl_->file, i));
  return out;
}

void ConfigNode::expect_map(const std::string& what) const {
  if (!is_map()) throw ConfigError(where(), what + " must be a mapping (key: value), got " + kind());
}

void ConfigNode::check_keys(const std::vector<std::string>& known, const std::string& what) const {
  for (const Entry& e : entries())
    if (std::find(known.begin(), known.end(), e.key) == known.end())
      throw ConfigError(e.key_where, unknown_message("key", e.key, " in " + what, join(known)));
}

std::string ConfigNode::scalar(const std::string& what) const {
  if (!is_scalar()) throw ConfigError(where(), what + " must be a single value, got " + kind());
  return impl_->node.Scalar();
}

bool ConfigNode::boolean(const std::string& what) const {
  Result<ParamValue> pv = parse_param_text(ParamKind::kBool, scalar(what));
  if (!pv) throw ConfigError(where(), what + ": " + pv.message());
  return pv->b;
}

double ConfigNode::number(const std::string& what, double lo, double hi) const {
  Result<ParamValue> pv = parse_param_text(ParamKind::kDouble, scalar(what));
  if (!pv) throw ConfigError(where(), what + ": " + pv.message());
  if (!(pv->d >= lo && pv->d <= hi))
    throw ConfigError(where(), what + " " + format_param(pv->d) + " is out of range (" + format_param(lo) + ".." +
                                   format_param(hi) + ")");
  return pv->d;
}

// Range-checked before it becomes a narrower integer: 4294967306 is too large, not 10.
long long ConfigNode::integer(const std::string& what, long long lo, long long hi) const {
  Result<ParamValue> pv = parse_param_text(ParamKind::kInt, scalar(what));
  if (!pv) throw ConfigError(where(), what + ": " + pv.message());
  if (pv->i < lo || pv->i > hi)
    throw ConfigError(where(), what + " " + std::to_string(pv->i) + " is out of range (" + std::to_string(lo) + ".." +
                                   std::to_string(hi) + ")");
  return pv->i;
}

Duration ConfigNode::duration(const std::string& what, Duration lo, Duration hi, const std::string& range) const {
  Duration d;
  try {
    d = parse_duration(scalar(what));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(where(), what + ": " + e.what());
  }
  if (d < lo || d > hi)
    throw ConfigError(where(), what + " " + format_duration(d) + " is out of range (" +
                                   (range.empty() ? format_duration(lo) + " .. " + format_duration(hi) : range) + ")");
  return d;
}

std::string ConfigNode::path(const std::string& what) const {
  return resolve_relative(scalar(what), directory_of(file()));
}

}  // namespace mca
