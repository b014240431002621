// Parameters of a module: typed (double, int, bool, string, enum), with default, bounds,
// unit and description. A *static* parameter is structural and set only at configuration;
// a *runtime* parameter may change while the part runs, and the change is applied by the
// module's loop at the next cycle boundary, never in the middle of a hook.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mca/status.h"

namespace mca {

class Module;

enum class ParamKind { kDouble, kInt, kBool, kString, kEnum };
const char* to_string(ParamKind k);

// A parsed, validated value on its way to a parameter (one field used per kind).
struct ParamValue {
  double d = 0.0;
  long long i = 0;
  bool b = false;
  std::string s;
};

// Optional facts about a parameter, chained: ParamInfo().unit("m").range(0, 1).runtime().
class ParamInfo {
 public:
  ParamInfo& unit(std::string u) { unit_ = std::move(u); return *this; }
  ParamInfo& describe(std::string d) { description_ = std::move(d); return *this; }
  ParamInfo& min(double v) { min_ = v; return *this; }
  ParamInfo& max(double v) { max_ = v; return *this; }
  ParamInfo& range(double lo, double hi) { min_ = lo; max_ = hi; return *this; }
  ParamInfo& runtime(bool r = true) { runtime_ = r; return *this; }
  // The value names files: relative paths in it are resolved against the directory of the
  // config file that set it (mca/paths.h); the module resolves with resolve_path().
  ParamInfo& file(bool f = true) { file_ = f; return *this; }

  std::string unit_;
  std::string description_;
  std::optional<double> min_, max_;
  bool runtime_ = false;
  bool file_ = false;
};

class ParameterBase {
 public:
  ParameterBase(Module* owner, std::string name, ParamKind kind, ParamInfo info);
  virtual ~ParameterBase() = default;
  ParameterBase(const ParameterBase&) = delete;
  ParameterBase& operator=(const ParameterBase&) = delete;

  const std::string& name() const { return name_; }
  ParamKind kind() const { return kind_; }
  const ParamInfo& info() const { return info_; }       // unit, bounds, description, flags
  bool is_runtime() const { return info_.runtime_; }    // may change while the part runs
  Module* owner() const { return owner_; }
  // Incremented by every applied change; a module can compare it to react to new values.
  uint64_t version() const { return version_; }

  virtual std::string value_text() const = 0;    // the current value as config text
  virtual std::string default_text() const = 0;  // the default as config text
  virtual std::string constraint_text() const;  // "[0, 10]", "one of: a, b", or ""

  // Parses and validates text for this parameter: the value, or the reason it is refused.
  virtual Result<ParamValue> parse(const std::string& text) const = 0;
  // Takes a parsed value, swapping it in (real-time safe: no allocation, nothing freed).
  virtual void apply(ParamValue& v) = 0;
  // parse + apply in one step (configuration time); an error says why nothing was applied.
  Status set_text(const std::string& text);

  // Directory that relative paths in the value are taken against: that of the config file
  // which set the value, "" (the current directory) for defaults, --set and code.
  const std::string& base_dir() const { return base_dir_; }
  void set_base_dir(std::string dir) { base_dir_ = std::move(dir); }
  // `path` (the value, or one item of it) as an absolute path under the rule of mca/paths.h.
  // Configuration time only (allocates).
  std::string resolve_path(const std::string& path) const;

 protected:
  Status check_bounds(double v) const;
  void bump() { ++version_; }

 private:
  Module* owner_;
  std::string name_;
  ParamKind kind_;
  ParamInfo info_;
  uint64_t version_ = 0;
  std::string base_dir_;
};

template <class T>
struct ParamTraits;
template <> struct ParamTraits<double> { static constexpr ParamKind kind = ParamKind::kDouble; };
template <> struct ParamTraits<int> { static constexpr ParamKind kind = ParamKind::kInt; };
template <> struct ParamTraits<bool> { static constexpr ParamKind kind = ParamKind::kBool; };
template <> struct ParamTraits<std::string> { static constexpr ParamKind kind = ParamKind::kString; };

// Config text as a value of `kind` (not kEnum: an enum is parsed by its parameter).
Result<ParamValue> parse_param_text(ParamKind kind, const std::string& text);
std::string format_param(double v);

// A typed parameter, declared as a member of the module:
//   Parameter<double> kp{this, "kp", 2.0, ParamInfo().unit("1/s").min(0).runtime()};
template <class T>
class Parameter : public ParameterBase {
  static_assert(std::is_same_v<T, double> || std::is_same_v<T, int> || std::is_same_v<T, bool> ||
                    std::is_same_v<T, std::string>,
                "Parameter<T>: T is double, int, bool or std::string; use EnumParameter for enums");

 public:
  Parameter(Module* owner, std::string name, T default_value, ParamInfo info = {})
      : ParameterBase(owner, std::move(name), ParamTraits<T>::kind, std::move(info)),
        value_(default_value),
        default_(std::move(default_value)) {}

  // The current value. Real-time safe; changes land between cycles, never during a hook.
  const T& get() const { return value_; }
  const T& operator()() const { return value_; }

  std::string value_text() const override { return text_of(value_); }
  std::string default_text() const override { return text_of(default_); }

  Result<ParamValue> parse(const std::string& text) const override {
    Result<ParamValue> r = parse_param_text(kind(), text);
    if (!r) return r;
    Status bounds;
    if constexpr (std::is_same_v<T, double>) bounds = check_bounds(r->d);
    if constexpr (std::is_same_v<T, int>) {
      const long long i = r->i;
      if (i < -2147483647LL - 1 || i > 2147483647LL)
        return Status::error("value " + text + (i < 0 ? " is too small" : " is too large") + ": it does not fit an int");
      bounds = check_bounds(double(i));
    }
    if (!bounds) return bounds;
    return r;
  }

  void apply(ParamValue& v) override {
    if constexpr (std::is_same_v<T, double>) value_ = v.d;
    else if constexpr (std::is_same_v<T, int>) value_ = int(v.i);
    else if constexpr (std::is_same_v<T, bool>) value_ = v.b;
    else value_.swap(v.s);
    bump();
  }

 private:
  static std::string text_of(const T& v) {
    if constexpr (std::is_same_v<T, double>) return format_param(v);
    else if constexpr (std::is_same_v<T, int>) return std::to_string(v);
    else if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
    else return v;
  }
  T value_;
  T default_;
};

// An enum parameter whose value is one of a fixed list of names:
//   EnumParameter<Mode> mode{this, "mode", Mode::kLoop, {{"stop", Mode::kStop}, {"loop", Mode::kLoop}}};
class EnumParameterBase : public ParameterBase {
 public:
  EnumParameterBase(Module* owner, std::string name, int default_value,
                    std::vector<std::pair<std::string, int>> choices, ParamInfo info);
  int index_value() const { return value_; }
  const std::string& value_name() const;
  std::string value_text() const override { return value_name(); }
  std::string default_text() const override;
  std::string constraint_text() const override;
  Result<ParamValue> parse(const std::string& text) const override;
  void apply(ParamValue& v) override;
  const std::vector<std::pair<std::string, int>>& choices() const { return choices_; }

 private:
  std::vector<std::pair<std::string, int>> choices_;
  int value_;
  int default_;
};

template <class E>
class EnumParameter : public EnumParameterBase {
 public:
  EnumParameter(Module* owner, std::string name, E default_value,
                std::vector<std::pair<std::string, E>> choices, ParamInfo info = {})
      : EnumParameterBase(owner, std::move(name), int(default_value), convert(std::move(choices)),
                          std::move(info)) {}
  E get() const { return E(index_value()); }
  E operator()() const { return get(); }

 private:
  static std::vector<std::pair<std::string, int>> convert(std::vector<std::pair<std::string, E>> c) {
    std::vector<std::pair<std::string, int>> out;
    for (auto& p : c) out.emplace_back(std::move(p.first), int(p.second));
    return out;
  }
};

}  // namespace mca
