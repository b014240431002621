// The protocol's parameters: every parameter of a part by its dotted name, and the requests
// getParameters, setParameters and (un)subscribeParameterUpdates. A set goes through
// ProtocolContext::set_parameter (Part::set_parameter: runtime parameters only, applied at the
// next cycle boundary); the table keeps its own copy of each value, never read from the loops.
#pragma once
#include <map>
#include <set>
#include <string>
#include <vector>

#include "mca/part.h"
#include "protocol.h"

namespace mca::live {

struct ParamEntry {
  std::string name;  // "vision.matcher.threshold"
  ParameterBase* p = nullptr;
  json value;  // the last value set
};

struct ParamTable {
  std::vector<ParamEntry> params;
  std::map<std::string, size_t> by_name;
  // Every parameter of every module of the part (not the root's).
  void add_part(const Part& part);
};

// A client's parameter subscriptions.
struct ParamSubs {
  std::set<std::string> names;
  bool all = false;
  bool wants(const std::string& name) const { return all || names.count(name) > 0; }
};

// {"name", "value"} (and "type": "float64" for a double).
json parameter_json(const ParamEntry& e);
// A parameterValues message of these parameters (with "id" unless null).
json parameter_values(const ParamTable& table, const std::vector<size_t>& which, const json& id = nullptr);

void get_parameters(const json& request, const ParamTable& table, Outcome& out);
// Every refusal is a status error (with the request's id); with an id, the answer is a
// parameterValues of what changed (possibly nothing), after those statuses.
void set_parameters(const json& request, const ProtocolContext& ctx, Outcome& out);
void subscribe_parameters(const json& request, bool on, const ParamTable& table, ParamSubs& subs, Outcome& out);

}  // namespace mca::live
