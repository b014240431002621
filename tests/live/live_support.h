// Shared by the live server tests: a small part with a probe module (every parameter kind,
// runtime and static), and helpers that wait for messages with deadlines.
#pragma once
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "mca/live_client.h"
#include "mca/live_server.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "support/slowdown.h"

namespace mca::test {

using json = nlohmann::json;
using std::chrono::milliseconds;

// so.value = gain * si.x + ci.offset; so.cycle = cycle; co.out = ci.offset.
class LiveProbe : public Module {
 public:
  SiElement x{this, "x"};
  CiElement offset{this, "offset", "mm"};
  SoElement value{this, "value", "mm"};
  SoElement cycles{this, "cycle"};
  CoElement out{this, "out"};
  Parameter<double> gain{this, "gain", 1.0, ParamInfo().range(0, 10).runtime().unit("1")};
  Parameter<int> count{this, "count", 3, ParamInfo().range(0, 100).runtime()};
  Parameter<bool> flag{this, "flag", false, ParamInfo().runtime()};
  Parameter<std::string> label{this, "label", "probe", ParamInfo().runtime()};
  Parameter<int> size{this, "size", 4, ParamInfo()};  // static
  // Cycles sensed, for a test thread to watch while the loop runs (LoopStats is the loop's
  // own, read after the run).
  std::atomic<uint64_t> sensed{0};
  void sense() override {
    value.set(gain() * x() + offset());
    cycles.set(double(cycle()));
    sensed.fetch_add(1, std::memory_order_relaxed);
  }
  void control() override { out.set(offset()); }
};

// A real-clock part: loop "fast" (2 ms) with group g, module g.m (LiveProbe).
inline std::unique_ptr<Part> probe_part(const std::string& name = "probe") {
  auto p = std::make_unique<Part>(name);
  p->add_loop("fast", LoopConfig{milliseconds(2)});
  p->add_group("g", "fast").add<LiveProbe>("m");
  p->build();
  return p;
}

// A board of the registered type `type`, allocated for one writer (codec tests).
inline std::unique_ptr<BlackboardBase> make_board(const std::string& type, const std::string& name) {
  BlackboardOptions bo;
  auto board = Registry::instance().find_blackboard(type)->make(name, bo);
  board->allocate(1);
  return board;
}
template <class T>
Blackboard<T>& typed_board(std::unique_ptr<BlackboardBase>& b) {
  return static_cast<Blackboard<T>&>(*b);
}

inline LiveConfig loopback(bool writes = false) {
  LiveConfig c;
  c.enabled = true;
  c.port = 0;
  c.allow_writes = writes;
  return c;
}

// Reads until `pred` accepts a message or the timeout passes; true if accepted.
inline bool read_until(LiveClient& c, milliseconds timeout, const std::function<bool(const LiveMessage&)>& pred) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  LiveMessage m;
  while (std::chrono::steady_clock::now() < end) {
    auto left = std::chrono::duration_cast<milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    if (!c.next(m, left)) break;
    if (pred(m)) return true;
  }
  return false;
}

inline json as_json(const LiveMessage& m) { return m.binary ? json() : json::parse(m.data, nullptr, false); }

// The next status message (level >= 1) within `timeout`, or null.
inline json next_status(LiveClient& c, milliseconds timeout = milliseconds(3000)) {
  json out;
  read_until(c, timeout, [&](const LiveMessage& m) {
    json j = as_json(m);
    if (j.is_object() && j.value("op", "") == "status") {
      out = j;
      return true;
    }
    return false;
  });
  return out;
}

// A part (by default probe_part()) with a started live server, both stopped at the end.
struct Running {
  std::unique_ptr<Part> part;
  std::unique_ptr<LiveServer> server;
  explicit Running(LiveConfig c = loopback(), std::unique_ptr<Part> p = probe_part()) : part(std::move(p)) {
    server = std::make_unique<LiveServer>(*part, c);
    part->start();
    server->start();
  }
  ~Running() {
    server->stop();
    part->stop();
  }
  std::string url() const { return server->url(); }
};

// Collects the data messages of subscription `sub` for `d`.
inline std::vector<std::pair<uint64_t, json>> collect(LiveClient& c, uint32_t sub, milliseconds d) {
  std::vector<std::pair<uint64_t, json>> out;
  read_until(c, d, [&](const LiveMessage& m) {
    LiveData x;
    if (parse_data(m, x) && x.subscription == sub) out.emplace_back(x.timestamp_ns, json::parse(x.payload, nullptr, false));
    return false;
  });
  return out;
}

}  // namespace mca::test
