// The statistics channel (stats_channel.h).
#include "stats_channel.h"

#include <algorithm>
#include <functional>

#include "mca/time.h"

namespace mca::live {

namespace {

const char* const kLoopFields[StatsTap::kLoopValues] = {"cycles", "overruns", "missed_periods", "max_lateness_us",
                                                         "wake_p50_us", "wake_p99_us", "wake_max_us"};
const char* const kModuleFields[StatsTap::kModuleValues] = {"sense_mean_us", "sense_max_us", "control_mean_us",
                                                             "control_max_us", "faults"};

// {"type":"object","properties":{"f1":{"type":"number"},...}}
template <size_t N>
std::string numbers_schema(const char* const (&fields)[N]) {
  std::string props;
  for (const char* f : fields) props += std::string(props.empty() ? "" : ",") + "\"" + f + "\":{\"type\":\"number\"}";
  return "{\"type\":\"object\",\"properties\":{" + props + "}}";
}

std::string stats_schema(const std::string& loops, const std::string& modules) {
  return "{\"$schema\":\"http://json-schema.org/draft-07/schema#\",\"title\":\"mcakit.Stats\",\"description\":\"the "
         "part's summary statistics, once a second: per loop cycles, overruns, wake-up latency (us); per module hook "
         "times (us) and faults; the live server's clients and drops\",\"type\":\"object\",\"properties\":{\"loops\":{"
         "\"type\":\"object\",\"properties\":{" + loops + "}},\"modules\":{\"type\":\"object\",\"properties\":{" +
         modules + "}},\"live\":{\"type\":\"object\",\"properties\":{\"clients\":{\"type\":\"number\"},\"messages_"
         "sent\":{\"type\":\"number\"},\"dropped\":{\"type\":\"number\"},\"tap_dropped\":{\"type\":\"number\"}}}}}";
}

// "name":{"f1":v1,...}, the first StatsTap::kModuleTickValues times `ticks_to_us`.
void append_fields(std::string& o, const std::string& name, const char* const* fields, const double* v, size_t n,
                   double ticks_to_us) {
  append_json_string(o, name);
  o += ":{";
  for (size_t k = 0; k < n; ++k) {
    if (k) o += ',';
    o += std::string("\"") + fields[k] + "\":";
    append_json_number(o, k < StatsTap::kModuleTickValues ? v[k] * ticks_to_us : v[k]);
  }
  o += '}';
}

}  // namespace

void StatsTap::capture(const CycleContext& ctx) {
  now_ns.store(ctx.now.count(), std::memory_order_relaxed);
  if (ctx.now < next) return;
  next = ctx.now + kStatsPeriod;
  const size_t h = head.load(std::memory_order_relaxed);
  if (h - tail.load(std::memory_order_acquire) >= kSlots) return;
  double* o = values.data() + (h % kSlots) * stride;
  const LoopStats& s = loop->stats();
  o[0] = double(s.cycles);
  o[1] = double(s.overruns);
  o[2] = double(s.missed_periods);
  o[3] = double(s.max_lateness_ns) * 1e-3;
  o[4] = double(s.wakeup.quantile(0.5)) * 1e-3;
  o[5] = double(s.wakeup.quantile(0.99)) * 1e-3;
  o[6] = double(s.wakeup.max()) * 1e-3;
  double* m = o + kLoopValues;
  for (const Module* mod : modules) {
    const ModuleStats& ms = mod->stats();
    // in hook clock ticks: the consumer turns them into microseconds (hook_ticks_to_ns may
    // wait to calibrate, which the loop must not)
    m[0] = ms.sense.timed ? double(ms.sense.total_ticks) / double(ms.sense.timed) : 0.0;
    m[1] = double(ms.sense.max_ticks);
    m[2] = ms.control.timed ? double(ms.control.total_ticks) / double(ms.control.timed) : 0.0;
    m[3] = double(ms.control.max_ticks);
    m[4] = double(ms.faults);
    m += kModuleValues;
  }
  head.store(h + 1, std::memory_order_release);
}

Channel StatsChannel::attach(Part& part, uint16_t id) {
  std::string loops_schema, modules_schema;
  for (const auto& l : part.loops()) {
    auto tap = std::make_unique<StatsTap>();
    tap->loop = l.get();
    std::function<void(const Module&)> visit = [&](const Module& m) {
      if (m.is_group()) {
        for (const auto& c : static_cast<const Group&>(m).children()) visit(*c);
      } else if (part.loop_of(m) == l.get()) {
        tap->modules.push_back(&m);
      }
    };
    visit(part.root());
    tap->stride = StatsTap::kLoopValues + StatsTap::kModuleValues * tap->modules.size();
    tap->values.assign(StatsTap::kSlots * tap->stride, 0.0);
    if (!loops_schema.empty()) loops_schema += ',';
    append_json_string(loops_schema, l->name());
    loops_schema += ":" + numbers_schema(kLoopFields);
    for (const Module* m : tap->modules) {
      if (!modules_schema.empty()) modules_schema += ',';
      append_json_string(modules_schema, m->path());
      modules_schema += ":" + numbers_schema(kModuleFields);
    }
    taps_.push_back(tap.get());
    latest_.emplace_back();
    part.add_tap(l->name(), std::move(tap));
  }
  Channel c;
  c.id = id;
  c.topic = "/mcakit/stats";
  c.kind = ChannelKind::kBlackboard;  // not a vector: nobody publishes to it
  c.message_encoding = "json";
  c.schema_name = "mcakit.Stats";
  c.schema_encoding = "jsonschema";
  c.schema = stats_schema(loops_schema, modules_schema);
  return c;
}

void StatsChannel::collect() {
  for (size_t i = 0; i < taps_.size(); ++i) {
    StatsTap& t = *taps_[i];
    for (;;) {
      const size_t tail = t.tail.load(std::memory_order_relaxed);
      if (tail == t.head.load(std::memory_order_acquire)) break;
      const double* v = t.values.data() + (tail % StatsTap::kSlots) * t.stride;
      latest_[i].assign(v, v + t.stride);
      t.tail.store(tail + 1, std::memory_order_release);
    }
  }
}

int64_t StatsChannel::latest_cycle_ns() const {
  int64_t t = std::numeric_limits<int64_t>::min();
  for (const StatsTap* tap : taps_) t = std::max(t, tap->now_ns.load(std::memory_order_relaxed));
  return t;
}

std::string StatsChannel::message(size_t clients, uint64_t sent, uint64_t dropped, uint64_t tap_dropped) const {
  std::string o = "{\"loops\":{";
  std::string mods;
  const double us_per_tick = double(hook_ticks_to_ns(1000000000)) * 1e-12;  // ticks -> us
  for (size_t i = 0; i < taps_.size(); ++i) {
    const auto& v = latest_[i];
    if (v.empty()) continue;
    if (o.back() != '{') o += ',';
    append_fields(o, taps_[i]->loop->name(), kLoopFields, v.data(), StatsTap::kLoopValues, 1.0);
    const double* m = v.data() + StatsTap::kLoopValues;
    for (const Module* mod : taps_[i]->modules) {
      if (!mods.empty()) mods += ',';
      append_fields(mods, mod->path(), kModuleFields, m, StatsTap::kModuleValues, us_per_tick);
      m += StatsTap::kModuleValues;
    }
  }
  return o + "},\"modules\":{" + mods + "},\"live\":{\"clients\":" + std::to_string(clients) +
         ",\"messages_sent\":" + std::to_string(sent) + ",\"dropped\":" + std::to_string(dropped) +
         ",\"tap_dropped\":" + std::to_string(tap_dropped) + "}}";
}

}  // namespace mca::live
