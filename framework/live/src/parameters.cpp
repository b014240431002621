// The protocol's parameters (parameters.h).
#include "parameters.h"

#include <cmath>

#include "live_limits.h"
#include "mca/parameter.h"

namespace mca::live {

namespace {

json current_value(ParameterBase& p) {
  if (auto* d = dynamic_cast<Parameter<double>*>(&p)) return d->get();
  if (auto* i = dynamic_cast<Parameter<int>*>(&p)) return i->get();
  if (auto* b = dynamic_cast<Parameter<bool>*>(&p)) return b->get();
  return p.value_text();  // string, enum
}

// The text Part::set_parameter takes for a JSON value, or why the value does not fit.
Result<std::string> param_text(const ParamEntry& e, const json& v) {
  const ParamKind k = e.p->kind();
  auto wrong = [&](const char* want) {
    return Status::error("parameter '" + e.name + "' is " + (k == ParamKind::kInt ? "an " : "a ") + to_string(k) +
                         ": give " + want + ", not " + json_type(v));
  };
  switch (k) {
    case ParamKind::kDouble:
      if (!v.is_number()) return wrong("a number");
      return format_param(v.get<double>());
    case ParamKind::kInt:
      if (v.is_number_integer()) return std::to_string(v.get<long long>());
      if (v.is_number_float()) {
        double d = v.get<double>();
        constexpr double kExact = 9e15;  // below 2^53, every whole number is a double exactly
        if (d == std::floor(d) && std::abs(d) < kExact) return std::to_string((long long)d);
      }
      return wrong("a whole number");
    case ParamKind::kBool:
      if (!v.is_boolean()) return wrong("true or false");
      return std::string(v.get<bool>() ? "true" : "false");
    case ParamKind::kString:
    case ParamKind::kEnum:
      if (!v.is_string()) return wrong("a string");
      return v.get<std::string>();
  }
  return wrong("a value");
}

// The names asked for (all when absent or empty), or false after a status error.
bool names_of(const json& j, const char* op, const ParamTable& table, std::vector<size_t>& which, Outcome& out) {
  auto n = j.find("parameterNames");
  if (n == j.end() || (n->is_array() && n->empty())) {
    for (size_t i = 0; i < table.params.size(); ++i) which.push_back(i);
    return true;
  }
  const std::string not_strings = std::string(op) + ": \"parameterNames\" must be an array of strings";
  if (!n->is_array()) {
    out.error(not_strings);
    return false;
  }
  size_t unknown = 0;
  std::string quoted;
  for (const json& v : *n) {
    if (!v.is_string()) {
      out.error(not_strings);
      return false;
    }
    auto it = table.by_name.find(v.get<std::string>());
    if (it != table.by_name.end()) {
      which.push_back(it->second);
    } else if (++unknown <= Outcome::kQuotedErrors) {
      quoted += std::string(unknown > 1 ? ", '" : "'") + clip(v.get<std::string>(), kEchoName) + "'";
    }
  }
  if (unknown == 1) out.error(std::string(op) + ": unknown parameter " + quoted);
  if (unknown > 1)
    out.error(std::string(op) + ": " + std::to_string(unknown) + " unknown parameters: " + quoted +
              (unknown > Outcome::kQuotedErrors ? " and " + std::to_string(unknown - Outcome::kQuotedErrors) + " more" : ""));
  return true;
}

// A checked {name, value} of a setParameters: its entry and the text for Part::set_parameter.
struct Checked {
  size_t index = 0;
  std::string text;
};

// One {name, value} of a setParameters checked (nothing set yet), or the refusal.
Result<Checked> check_one(const json& p, const ProtocolContext& ctx) {
  if (!p.is_object() || !p.contains("name") || !p["name"].is_string())
    return Status::error("setParameters: each parameter needs a \"name\" string");
  const std::string name = p["name"];
  auto it = ctx.params->by_name.find(name);
  if (it == ctx.params->by_name.end())
    return Status::error("setParameters: unknown parameter '" + clip(name, kEchoName) + "'");
  ParamEntry& e = ctx.params->params[it->second];
  if (!p.contains("value") || p["value"].is_null())
    return Status::error("setParameters: parameter '" + name + "' cannot be unset; give a value");
  if (!e.p->is_runtime())
    return Status::error("setParameters: parameter '" + name +
                         "' is static: set it in the config or with --set before the part starts");
  Result<std::string> text = param_text(e, p["value"]);
  if (!text) return Status::error("setParameters: " + text.message());
  Result<ParamValue> pv = e.p->parse(*text);
  if (!pv) return Status::error("setParameters: parameter '" + name + "': " + pv.message());
  return Checked{it->second, *text};
}

// Sets a checked parameter (e.value updated), or the part's refusal.
Status apply_one(const ProtocolContext& ctx, const Checked& c) {
  ParamEntry& e = ctx.params->params[c.index];
  Status set = ctx.set_parameter(e.name, c.text);
  if (!set) return Status::error("setParameters: " + set.message());
  Result<ParamValue> pv = e.p->parse(c.text);  // accepted just now, so it parses
  if (!pv) return Status::error("setParameters: " + pv.message());
  const std::string* text = &c.text;
  switch (e.p->kind()) {
    case ParamKind::kDouble: e.value = pv->d; break;
    case ParamKind::kInt: e.value = pv->i; break;
    case ParamKind::kBool: e.value = pv->b; break;
    default: e.value = *text;
  }
  return {};
}

}  // namespace

void ParamTable::add_part(const Part& part) {
  std::function<void(const Module&)> visit = [&](const Module& m) {
    if (&m != &part.root())
      for (ParameterBase* p : m.parameters()) {
        ParamEntry e;
        e.name = m.path() + "." + p->name();
        e.p = p;
        e.value = current_value(*p);
        by_name[e.name] = params.size();
        params.push_back(std::move(e));
      }
    if (m.is_group())
      for (const auto& c : static_cast<const Group&>(m).children()) visit(*c);
  };
  visit(part.root());
}

json parameter_json(const ParamEntry& e) {
  json j{{"name", e.name}, {"value", e.value}};
  if (e.p->kind() == ParamKind::kDouble) j["type"] = "float64";
  return j;
}

json parameter_values(const ParamTable& table, const std::vector<size_t>& which, const json& id) {
  json out{{"op", "parameterValues"}, {"parameters", json::array()}};
  for (size_t i : which) out["parameters"].push_back(parameter_json(table.params[i]));
  if (!id.is_null()) out["id"] = id;
  return out;
}

void get_parameters(const json& request, const ParamTable& table, Outcome& out) {
  std::vector<size_t> which;
  if (!names_of(request, "getParameters", table, which, out)) return;
  out.replies.push_back(parameter_values(table, which, request.contains("id") ? request["id"] : json()));
}

// A batch is checked whole before any of it is set: one refusal refuses it all.
void set_parameters(const json& request, const ProtocolContext& ctx, Outcome& out) {
  const json id = request.contains("id") ? request["id"] : json();
  auto ps = request.find("parameters");
  if (!ctx.allow_writes) {
    out.error("setParameters: writes are off on this server (live.allow_writes: true turns them on)", id);
  } else if (ps == request.end() || !ps->is_array()) {
    out.error("setParameters: needs \"parameters\": [{name, value}, ...]", id);
  } else if (ps->size() > kMaxSetParameters) {
    out.error("setParameters: " + std::to_string(ps->size()) + " parameters in one request; at most " +
                  std::to_string(kMaxSetParameters) + " (nothing was set)", id);
  } else {
    std::vector<Checked> batch;
    for (const json& p : *ps) {
      Result<Checked> c = check_one(p, ctx);
      if (c) batch.push_back(*c);
      else out.error(c.message(), id);
    }
    if (out.errors() > 0 && ps->size() > 1) out.conclude("a batch is set whole or not at all: nothing was set");
    for (size_t i = 0; out.errors() == 0 && i < batch.size(); ++i) {
      Status set = apply_one(ctx, batch[i]);
      if (set) out.changed.push_back(batch[i].index);
      else out.error(set.message(), id);
    }
  }
  if (!id.is_null()) out.replies.push_back(parameter_values(*ctx.params, out.changed, id));
}

void subscribe_parameters(const json& request, bool on, const ParamTable& table, ParamSubs& subs, Outcome& out) {
  auto n = request.find("parameterNames");
  if (n == request.end() || (n->is_array() && n->empty())) {
    subs.all = on;
    if (!on) subs.names.clear();
    return;
  }
  std::vector<size_t> which;
  if (!names_of(request, on ? "subscribeParameterUpdates" : "unsubscribeParameterUpdates", table, which, out)) return;
  for (size_t i : which) {
    if (on) subs.names.insert(table.params[i].name);
    else subs.names.erase(table.params[i].name);
  }
}

}  // namespace mca::live
