// mca live list|echo|get|set URL ...: a terminal client of a part's live server (mca/live_client.h).
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "mca/channels.h"
#include "mca/live_client.h"
#include "mca/time.h"

namespace mca::tool {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

const char* kLiveUsage =
    "Usage: mca live COMMAND URL ...   (URL: ws://HOST:PORT of a part run with --live)\n"
    "  list URL                   the server, its channels (id, topic, schema) and capabilities\n"
    "  echo URL TOPIC [--rate HZ] [--count N] [--duration D] [--plain]\n"
    "                             the messages of one topic: on a terminal a table that refreshes in place\n"
    "                             (like watch), else one line per message: time_s json\n"
    "  get URL [PATTERN]          parameters (all, or those matching a glob like 'hand.*'): name = value\n"
    "  set URL NAME VALUE         set a runtime parameter (the part needs live.allow_writes: true)\n"
    "Exit codes: 0 success, 1 no server, unknown topic or parameter, refused; 2 usage error.\n";

struct Usage {
  std::string message;
};

std::string value_text(const LiveValue& v) {
  if (v.kind() == LiveValue::Kind::kString) return v.as_string();
  if (v.kind() == LiveValue::Kind::kDouble) return format_param(v.as_double());
  return v.json_text();
}

LiveValue value_of(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  char* end = nullptr;
  errno = 0;
  double d = std::strtod(text.c_str(), &end);
  if (!text.empty() && end && *end == 0 && errno == 0 && std::isfinite(d)) {
    if (text.find_first_of(".eE") == std::string::npos && std::abs(d) < 9e15) return (long long)d;
    return d;
  }
  return text;
}

int list(const std::string& url) {
  LiveClient c(url);
  const LiveServerInfo& info = c.server_info();
  std::cout << "server:       " << (info.name.empty() ? "?" : info.name) << " (" << c.subprotocol() << ")\n";
  std::string caps;
  for (const auto& x : info.capabilities) caps += (caps.empty() ? "" : ", ") + x;
  std::cout << "capabilities: " << caps << "\n";
  for (const auto& [key, value] : info.metadata) std::cout << "  " << key << ": " << value << "\n";
  std::cout << "channels:     " << c.channels().size() << "\n";
  size_t w = 0;
  for (const auto& ch : c.channels()) w = std::max(w, ch.topic.size());
  for (const auto& ch : c.channels())
    std::cout << std::setw(5) << ch.id << "  " << std::left << std::setw(int(w)) << ch.topic << std::right << "  "
              << ch.schema_name << " (" << ch.encoding << ")\n";
  return 0;
}

const LiveChannel& channel_or_throw(const LiveClient& c, const std::string& topic) {
  if (const LiveChannel* ch = c.find(topic)) return *ch;
  // the near ones: same first segment (the group) and the same last one (the vector), or the same module
  auto first = [](const std::string& t) { return t.substr(0, t.find('/', 1)); };
  auto last = [](const std::string& t) { return t.substr(t.rfind('/')); };
  auto module = [](const std::string& t) { return t.substr(0, t.rfind('/')); };
  std::string near;
  for (const auto& ch : c.channels())
    if ((first(ch.topic) == first(topic) && last(ch.topic) == last(topic)) || module(ch.topic) == module(topic))
      near += (near.empty() ? "" : ", ") + ch.topic;
  throw std::runtime_error("no channel '" + topic + "' on " + (c.server_info().name.empty() ? "the server" : c.server_info().name) +
                           (near.empty() ? "; 'mca live list URL' shows them" : "; near: " + near));
}

// A line (or table rows) for one payload: vector values as they are, images by size.
void render_table(std::ostream& out, const std::string& topic, double t, uint64_t n, const json& j) {
  out << "\033[H\033[2J" << topic << "   t = " << std::fixed << std::setprecision(3) << t << " s   message " << n
      << std::defaultfloat << "\n\n";
  if (!j.is_object()) {
    out << j.dump() << "\n";
    return;
  }
  size_t w = 0;
  for (auto it = j.begin(); it != j.end(); ++it) w = std::max(w, it.key().size());
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string v;
    if (it.value().is_string() && it.value().get<std::string>().size() > 64)
      v = "(" + std::to_string(it.value().get<std::string>().size()) + " characters)";
    else if (it.value().is_number())
      v = format_param(it.value().get<double>());
    else
      v = it.value().dump().substr(0, 120);
    out << "  " << std::left << std::setw(int(w)) << it.key() << std::right << "  " << v << "\n";
  }
  out << std::flush;
}

int echo(const std::string& url, const std::string& topic, double rate, long long count, Duration duration, bool plain) {
  LiveClient c(url);
  const LiveChannel& ch = channel_or_throw(c, topic);
  uint32_t sub = c.subscribe(ch.id);
  const bool table = !plain && isatty(STDOUT_FILENO);
  const auto period = rate > 0 ? std::chrono::duration<double>(1.0 / rate) : std::chrono::duration<double>(0);
  const auto end = duration.count() > 0 ? Clock::now() + duration : Clock::time_point::max();
  Clock::time_point last{};
  long long shown = 0;
  uint64_t seen = 0;
  while (Clock::now() < end && (count <= 0 || shown < count)) {
    LiveMessage m;
    auto left = std::min<Clock::duration>(end - Clock::now(), std::chrono::milliseconds(500));
    if (!c.next(m, std::chrono::duration_cast<std::chrono::milliseconds>(left))) continue;
    LiveData d;
    if (!m.binary) {
      json j = json::parse(m.data, nullptr, false);
      if (j.is_object() && j.value("op", "") == "status" && j.value("level", 0) >= 1)
        std::cerr << "mca live: server: " << j.value("message", "") << "\n";
      continue;
    }
    if (!parse_data(m, d) || d.subscription != sub) continue;
    ++seen;
    const auto now = Clock::now();
    if (period.count() > 0 && now - last < period) continue;
    last = now;
    ++shown;
    const double t = double(d.timestamp_ns) * 1e-9;
    if (table) {
      render_table(std::cout, topic, t, seen, json::parse(d.payload, nullptr, false));
    } else {
      std::cout << std::fixed << std::setprecision(9) << t << std::defaultfloat << ' ';
      if (d.payload.size() > 4096) {
        json j = json::parse(d.payload, nullptr, false);
        if (j.is_object() && j.contains("data"))
          j["data"] = "(" + std::to_string(j["data"].is_string() ? j["data"].get<std::string>().size() : 0) + " characters)";
        std::cout << j.dump() << "\n";
      } else {
        std::cout << d.payload << "\n";
      }
      std::cout.flush();
    }
  }
  return 0;
}

int get(const std::string& url, const std::string& pattern) {
  LiveClient c(url, std::chrono::milliseconds(5000), {"foxglove.sdk.v1", "foxglove.websocket.v1"}, false);
  const std::vector<LiveParameter> ps = c.get_parameters({});
  size_t n = 0;
  for (const auto& p : ps) {
    if (!pattern.empty() && !topic_matches(pattern, p.name)) continue;
    std::cout << p.name << " = " << value_text(p.value) << "\n";
    ++n;
  }
  if (n == 0 && !pattern.empty()) {
    std::cerr << "mca live get: no parameter matches '" << pattern << "' (of " << ps.size() << ")\n";
    return 1;
  }
  return 0;
}

int set(const std::string& url, const std::string& name, const std::string& value) {
  LiveClient c(url, std::chrono::milliseconds(5000), {"foxglove.sdk.v1", "foxglove.websocket.v1"}, false);
  Status set = c.set_parameter(name, value_of(value));
  if (!set) {
    std::cerr << "mca live set: " << set.message() << "\n";
    return 1;
  }
  for (const auto& p : c.get_parameters({name})) std::cout << p.name << " = " << value_text(p.value) << "\n";
  return 0;
}

}  // namespace

int live_command(int argc, char** argv) {
  // The part runner blocks the stop signals in the whole process; a client stops on them.
  sigset_t stop = Part::stop_signals();
  pthread_sigmask(SIG_UNBLOCK, &stop, nullptr);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    (args.empty() ? std::cerr : std::cout) << kLiveUsage;
    return args.empty() ? 2 : 0;
  }
  const std::string cmd = args[0];
  try {
    std::vector<std::string> pos;
    double rate = 0;
    long long count = 0;
    Duration duration{0};
    bool plain = false;
    for (size_t i = 1; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= args.size()) throw Usage{a + " needs a value"};
        return args[++i];
      };
      if (a == "--help" || a == "-h") {
        std::cout << kLiveUsage;
        return 0;
      } else if (cmd == "echo" && a == "--rate") {
        std::string v = value();
        char* end = nullptr;
        rate = std::strtod(v.c_str(), &end);
        if (*end || !(rate > 0)) throw Usage{"--rate '" + v + "': a positive number of messages per second"};
      } else if (cmd == "echo" && (a == "--count" || a == "-n")) {
        std::string v = value();
        char* end = nullptr;
        count = std::strtoll(v.c_str(), &end, 10);
        if (*end || count <= 0) throw Usage{"--count '" + v + "': a positive whole number"};
      } else if (cmd == "echo" && (a == "--duration" || a == "-d")) {
        std::string v = value();
        try {
          duration = parse_duration(v);
        } catch (const std::invalid_argument& e) {
          throw Usage{"--duration: " + std::string(e.what())};
        }
      } else if (cmd == "echo" && a == "--plain") {
        plain = true;
      } else if (a.size() > 1 && a[0] == '-' && !(cmd == "set" && pos.size() == 3 - 1)) {
        throw Usage{"unknown option '" + a + "'"};
      } else {
        pos.push_back(a);
      }
    }
    auto want = [&](size_t lo, size_t hi, const char* shape) {
      if (pos.size() < lo || pos.size() > hi) throw Usage{std::string("usage: mca live ") + shape};
    };
    if (cmd == "list") {
      want(1, 1, "list URL");
      return list(pos[0]);
    }
    if (cmd == "echo") {
      want(2, 2, "echo URL TOPIC [--rate HZ] [--count N] [--duration D] [--plain]");
      return echo(pos[0], pos[1], rate, count, duration, plain);
    }
    if (cmd == "get") {
      want(1, 2, "get URL [PATTERN]");
      return get(pos[0], pos.size() > 1 ? pos[1] : "");
    }
    if (cmd == "set") {
      want(3, 3, "set URL NAME VALUE");
      return set(pos[0], pos[1], pos[2]);
    }
    throw Usage{"unknown command '" + cmd + "' (list, echo, get, set)"};
  } catch (const Usage& u) {
    std::cerr << "mca live: " << u.message << "\n(see mca live --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mca live " << cmd << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace mca::tool
