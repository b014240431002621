// Recording elements into columns (trace.h).
#include "trace.h"

#include <cstdio>
#include <stdexcept>

#include "mca/edge.h"
#include "mca/mcap.h"

namespace mca::py {

void TraceData::drain() {
  if (!observer) return;
  while (std::optional<Sample> s = observer->pop()) {
    time.push_back(to_seconds(s->time));
    cycle.push_back(double(s->cycle));
    for (size_t i = 0; i < columns.size(); ++i) columns[i].push_back(s->values[i]);
  }
}

size_t TraceData::column_of(const std::string& key) const {
  for (size_t i = 0; i < paths.size(); ++i)
    if (paths[i] == key) return i;
  size_t found = paths.size(), count = 0;
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == key) found = i, ++count;
  if (count == 1) return found;
  if (count > 1) throw std::out_of_range("'" + key + "' names " + std::to_string(count) + " columns; use the full path: " + join(paths));
  throw std::out_of_range(unknown_message("column", key, " of the trace", join(paths)));
}

namespace {

// A number as JSON (NaN and infinities, which JSON lacks, as null).
void append_number(std::string& out, double v) {
  if (v != v || v - v != 0) {
    out += "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out += buf;
}

}  // namespace

void TraceData::to_mcap(const std::string& file) const {
  mcap::Writer w(file);
  std::string schema = R"({"type":"object","properties":{"time":{"type":"number"},"cycle":{"type":"number"})";
  for (const auto& p : paths) schema += ",\"" + p + "\":{\"type\":\"number\"}";
  schema += "}}";
  const uint16_t sid = w.add_schema("mcakit.Trace", "jsonschema", schema);
  const uint16_t cid = w.add_channel(sid, "/trace/" + loop, "json");
  std::string msg;
  for (size_t r = 0; r < time.size(); ++r) {
    msg = "{\"time\":";
    append_number(msg, time[r]);
    msg += ",\"cycle\":";
    append_number(msg, cycle[r]);
    for (size_t c = 0; c < paths.size(); ++c) {
      msg += ",\"" + paths[c] + "\":";
      append_number(msg, columns[c][r]);
    }
    msg += '}';
    const uint64_t ns = uint64_t(time[r] * 1e9 + 0.5);
    w.write(cid, uint32_t(r), ns, ns, msg.data(), msg.size());
  }
  w.finish();
}

std::vector<std::string> expand_elements(const Part& part, const std::vector<std::string>& specs, std::string& loop) {
  std::vector<std::string> out;
  for (const auto& spec : specs) {
    Endpoint ep = parse_endpoint(spec, {});
    const Module& m = part.get(join(ep.path, "."));
    const Loop* l = part.loop_of(m);
    if (!l) throw ConfigError("'" + spec + "' belongs to no loop; record a module inside a group");
    if (loop.empty()) loop = l->name();
    if (l->name() != loop)
      throw ConfigError("'" + spec + "' runs in loop '" + l->name() + "', the others in '" + loop + "'; record one loop per trace");
    const DataVector& v = m.vec(ep.kind);
    const std::string base = m.path() + "." + to_string(ep.kind) + ".";
    if (!ep.has_selection) {
      for (const auto& e : v.elements()) out.push_back(base + e.name);
      continue;
    }
    for (const auto& item : ep.items) {
      if (v.find(item)) {
        out.push_back(base + item);
        continue;
      }
      // an index "3" or a range "0:4" (end excluded), as in edges
      size_t colon = item.find(':'), lo = 0, hi = 0;
      try {
        lo = std::stoul(item.substr(0, colon));
        hi = colon == std::string::npos ? lo + 1 : std::stoul(item.substr(colon + 1));
      } catch (const std::exception&) {
        throw ConfigError(unknown_message("element", item, " of " + base.substr(0, base.size() - 1), v.names()));
      }
      if (lo >= hi || hi > v.size())
        throw ConfigError("'" + spec + "': " + item + " is outside 0:" + std::to_string(v.size()));
      for (size_t i = lo; i < hi; ++i) out.push_back(base + v.element(i).name);
    }
  }
  if (out.empty()) throw ConfigError("record(): name at least one element, like 'group.module.so.position'");
  return out;
}

std::shared_ptr<TraceData> record(Part& part, const std::vector<std::string>& specs, size_t capacity) {
  auto t = std::make_shared<TraceData>();
  t->paths = expand_elements(part, specs, t->loop);
  for (const auto& p : t->paths) t->names.push_back(p.substr(p.rfind('.') + 1));
  t->columns.resize(t->paths.size());
  t->observer = &part.observe(t->loop, t->paths, capacity);
  if (part.sim_clock()) part.add_sim_consumer([t] { t->drain(); });
  return t;
}

}  // namespace mca::py
