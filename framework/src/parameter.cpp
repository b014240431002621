#include "mca/parameter.h"

#include "mca/paths.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "mca/module.h"
#include "module_state.h"

namespace mca {

const char* to_string(ParamKind k) {
  switch (k) {
    case ParamKind::kDouble: return "double";
    case ParamKind::kInt: return "int";
    case ParamKind::kBool: return "bool";
    case ParamKind::kString: return "string";
    case ParamKind::kEnum: return "enum";
  }
  return "?";
}

std::string format_param(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", v);  // plain for everyday values: 10, 0.1, 5000
  if (std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

ParameterBase::ParameterBase(Module* owner, std::string name, ParamKind kind, ParamInfo info)
    : owner_(owner), name_(std::move(name)), kind_(kind), info_(std::move(info)) {
  if (owner_) detail::ModuleState::add_parameter(*owner_, this);
}

std::string ParameterBase::constraint_text() const {
  if (!info_.min_ && !info_.max_) return "";
  std::string s = "[";
  s += info_.min_ ? format_param(*info_.min_) : "-inf";
  s += ", ";
  s += info_.max_ ? format_param(*info_.max_) : "inf";
  return s + "]";
}

Status ParameterBase::check_bounds(double v) const {
  if (info_.min_ && v < *info_.min_)
    return Status::error("value " + format_param(v) + " is below the minimum " + format_param(*info_.min_) +
                         (info_.unit_.empty() ? "" : " " + info_.unit_));
  if (info_.max_ && v > *info_.max_)
    return Status::error("value " + format_param(v) + " is above the maximum " + format_param(*info_.max_) +
                         (info_.unit_.empty() ? "" : " " + info_.unit_));
  return {};
}

std::string ParameterBase::resolve_path(const std::string& path) const { return resolve_relative(path, base_dir_); }

Status ParameterBase::set_text(const std::string& text) {
  Result<ParamValue> v = parse(text);
  if (!v) return v.status();
  apply(*v);
  return {};
}

Result<ParamValue> parse_param_text(ParamKind kind, const std::string& text) {
  ParamValue out;
  switch (kind) {
    case ParamKind::kDouble: {
      const char* s = text.c_str();
      char* end = nullptr;
      errno = 0;
      double v = std::strtod(s, &end);
      if (text.empty() || *end != '\0') return Status::error("expects a finite number (double), got '" + text + "'");
      if (std::isnan(v)) return Status::error("expects a finite number (double), got '" + text + "': not a number");
      if (std::isinf(v) || (errno == ERANGE && std::fabs(v) > 1.0))
        return Status::error("expects a finite number (double), got '" + text + "': too large");
      if (errno == ERANGE) return Status::error("expects a finite number (double), got '" + text + "': too close to 0 to represent");
      out.d = v;
      return out;
    }
    case ParamKind::kInt: {
      const char* s = text.c_str();
      char* end = nullptr;
      errno = 0;
      long long v = std::strtoll(s, &end, 10);
      if (text.empty() || *end != '\0') return Status::error("expects an integer (int), got '" + text + "'");
      if (errno == ERANGE) return Status::error("expects an integer (int), got '" + text + "': too large");
      out.i = v;
      return out;
    }
    case ParamKind::kBool: {
      if (text == "true" || text == "yes" || text == "on" || text == "1" || text == "True") {
        out.b = true;
        return out;
      }
      if (text == "false" || text == "no" || text == "off" || text == "0" || text == "False") {
        out.b = false;
        return out;
      }
      return Status::error("expects a boolean (true/false), got '" + text + "'");
    }
    case ParamKind::kString:
      out.s = text;
      return out;
    case ParamKind::kEnum:
      return Status::error("internal: enum parsed by its parameter");
  }
  return Status::error("unknown parameter kind");
}

EnumParameterBase::EnumParameterBase(Module* owner, std::string name, int default_value,
                                     std::vector<std::pair<std::string, int>> choices, ParamInfo info)
    : ParameterBase(owner, std::move(name), ParamKind::kEnum, std::move(info)),
      choices_(std::move(choices)),
      value_(default_value),
      default_(default_value) {}

const std::string& EnumParameterBase::value_name() const {
  for (const auto& c : choices_)
    if (c.second == value_) return c.first;
  static const std::string unknown = "?";
  return unknown;
}

std::string EnumParameterBase::default_text() const {
  for (const auto& c : choices_)
    if (c.second == default_) return c.first;
  return "?";
}

std::string EnumParameterBase::constraint_text() const {
  std::string s = "one of: ";
  for (size_t i = 0; i < choices_.size(); ++i) s += (i ? ", " : "") + choices_[i].first;
  return s;
}

Result<ParamValue> EnumParameterBase::parse(const std::string& text) const {
  for (const auto& c : choices_)
    if (c.first == text) {
      ParamValue out;
      out.i = c.second;
      return out;
    }
  return Status::error("expects " + constraint_text() + "; got '" + text + "'");
}

void EnumParameterBase::apply(ParamValue& v) {
  value_ = int(v.i);
  bump();
}

}  // namespace mca
