// The live server, in one run against floors measured in the same run:
//  1. wake-up latency p99 and overruns of a 1 kHz loop (20 modules x 8 elements) with 4 live
//     clients subscribed to every channel (at the default rate_hz 30, and at 1000: every cycle
//     is sent) vs no client, in interleaved 1 s rounds. The clients read on threads of their
//     own at nice 10, standing for viewers in other processes (below the loops, like the
//     server's thread);
//  2. cycle-to-client latency of a vector message on loopback (the loop writes the monotonic
//     time into the vector; the client reads the message and the clock) against a bare Beast
//     WebSocket server pushing a message of the same size stamped the same way.
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "mca/live_client.h"
#include "mca/live_server.h"
#include "mca/stats.h"

using namespace mca;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;

namespace {

int64_t mono_ns() { return monotonic_now().count(); }

class Tick : public Module {
 public:
  Tick() {
    std::vector<ElementSpec> e;
    for (int i = 0; i < 8; ++i) e.push_back({"x" + std::to_string(i), "m", 0, ""});
    declare(VectorKind::kSO, e);
  }
  void sense() override {
    for (size_t i = 0; i < so().size(); ++i) so().set(i, double(cycle()) * 0.001 * double(i + 1));
  }
};

// so.t = the monotonic clock at the end of sense() (ns), and padding to a realistic size.
class Stamp : public Module {
 public:
  SoElement t{this, "t", "ns"};
  SoBlock pad{this, "pad", 7};
  void sense() override {
    for (size_t i = 0; i < pad.size(); ++i) pad.set(i, 0.123456789 * double(i + cycle()));
    t.set(double(mono_ns()));
  }
};

void row(const char* name, const LatencyHistogram& h, uint64_t overruns) {
  std::printf("  %-28s %10llu %10.1f %10.1f %10.1f %10llu\n", name, (unsigned long long)h.count(), h.quantile(0.5) / 1e3,
              h.quantile(0.99) / 1e3, double(h.max()) / 1e3, (unsigned long long)overruns);
}

// A client subscribed to everything, reading on its own thread until `stop`.
struct Reader {
  std::unique_ptr<LiveClient> c;
  std::thread t;
  std::atomic<uint64_t> messages{0};
  Reader(const std::string& url, std::atomic<bool>& stop) : c(std::make_unique<LiveClient>(url)) {
    for (const auto& ch : c->channels()) c->subscribe(ch.id);
    t = std::thread([this, &stop] {
      setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), 10);
      LiveMessage m;
      while (!stop.load())
        if (c->next(m, std::chrono::milliseconds(50))) messages.fetch_add(1, std::memory_order_relaxed);
    });
  }
  ~Reader() { t.join(); }
};

// Cycle-to-client: `n` messages of the Stamp module's /g/s/so.
LatencyHistogram live_latency(int n, size_t& payload) {
  Part part("stamp");
  part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
  part.add_group("g", "l").add<Stamp>("s");
  part.build();
  LiveConfig cfg;
  cfg.port = 0;
  cfg.rate_hz = 1000;
  LiveServer server(part, cfg);
  part.start();
  server.start();
  LatencyHistogram h;
  {
    LiveClient c(server.url());
    uint32_t sub = c.subscribe(c.find("/g/s/so")->id);
    LiveMessage m;
    int warm = 200;
    while (h.count() < uint64_t(n)) {
      if (!c.next(m, std::chrono::seconds(2))) break;
      LiveData d;
      if (!parse_data(m, d) || d.subscription != sub) continue;
      const int64_t now = mono_ns();
      payload = m.data.size();
      json j = json::parse(d.payload);
      if (warm > 0) {
        --warm;
        continue;
      }
      h.record(now - int64_t(j["t"].get<double>()));
    }
  }
  server.stop();
  part.stop();
  return h;
}

// The floor: a bare Beast server pushing `payload`-byte binary messages stamped with the
// monotonic clock every millisecond; the client reads and takes the clock.
LatencyHistogram beast_latency(int n, size_t payload) {
  net::io_context ioc;
  tcp::acceptor acc(ioc, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  const int port = acc.local_endpoint().port();
  std::atomic<bool> stop{false};
  std::thread server([&] {
    tcp::socket s = acc.accept();
    websocket::stream<tcp::socket> ws(std::move(s));
    ws.accept();
    ws.binary(true);
    std::string msg(payload, 'x');
    auto next = std::chrono::steady_clock::now();
    beast::error_code ec;
    while (!stop.load() && !ec) {
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
      const int64_t t = mono_ns();
      std::memcpy(&msg[0], &t, sizeof t);
      ws.write(net::buffer(msg), ec);
    }
  });
  net::io_context cio;
  websocket::stream<tcp::socket> ws(cio);
  ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), uint16_t(port)));
  ws.handshake("127.0.0.1", "/");
  LatencyHistogram h;
  beast::flat_buffer buf;
  int warm = 200;
  while (h.count() < uint64_t(n)) {
    ws.read(buf);
    const int64_t now = mono_ns();
    int64_t t;
    std::memcpy(&t, buf.cdata().data(), sizeof t);
    buf.consume(buf.size());
    if (warm > 0) {
      --warm;
      continue;
    }
    h.record(now - t);
  }
  stop.store(true);
  beast::error_code ec;
  ws.next_layer().close(ec);
  server.join();
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 6;
  int samples = 2000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--samples") == 0 && i + 1 < argc) samples = std::atoi(argv[++i]);
    else {
      std::printf("Usage: bench_live [--seconds N] [--samples N]\n"
                  "1 kHz loop wake-up p99 and overruns with 4 live clients subscribed to everything vs none;\n"
                  "cycle-to-client latency of a vector message vs a bare Beast push of the same size.\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  // 1. the loop with and without clients
  std::printf("1 kHz loop (20 modules x 8 elements), %.0f s each with no client, with 4 live clients subscribed to\n"
              "every channel at the default rate (30/s per channel) and at 1000/s (every cycle sent); interleaved 1 s rounds\n",
              seconds);
  const char* names[3] = {"no client", "4 clients, 30/s per channel", "4 clients, every cycle"};
  const double rates[3] = {0, 30, 1000};
  LatencyHistogram h[3];
  uint64_t over[3] = {0, 0, 0}, sent[3] = {0, 0, 0}, received[3] = {0, 0, 0}, dropped[3] = {0, 0, 0};
  const int rounds = std::max(1, int(seconds + 0.5));
  for (int r = 0; r < rounds; ++r) {
    for (int k = 0; k < 3; ++k) {
      Part part("latency");
      part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
      Group& g = part.add_group("g", "l");
      for (int i = 0; i < 20; ++i) g.add<Tick>("t" + std::to_string(i));
      part.build();
      std::unique_ptr<LiveServer> server;
      std::atomic<bool> stop{false};
      std::vector<std::unique_ptr<Reader>> readers;
      if (rates[k] > 0) {
        LiveConfig cfg;
        cfg.port = 0;
        cfg.rate_hz = rates[k];
        server = std::make_unique<LiveServer>(part, cfg);
      }
      part.start();
      if (server) {
        server->start();
        for (int c = 0; c < 4; ++c) readers.push_back(std::make_unique<Reader>(server->url(), stop));
      }
      part.run_for(std::chrono::seconds(1));
      part.stop();
      if (server) {
        stop.store(true);
        for (auto& rd : readers) received[k] += rd->messages.load();
        readers.clear();
        sent[k] += server->messages_sent();
        dropped[k] += server->dropped() + server->tap_dropped();
        server->stop();
      }
      h[k].merge(part.loop("l")->stats().wakeup);
      over[k] += part.loop("l")->stats().overruns;
    }
  }
  std::printf("  %-28s %10s %10s %10s %10s %10s\n", "loop", "cycles", "p50 us", "p99 us", "max us", "overruns");
  for (int k = 0; k < 3; ++k) row(names[k], h[k], over[k]);
  for (int k = 1; k < 3; ++k)
    std::printf("  %s: the server sent %llu data messages (the clients read %llu frames, time messages included), %llu dropped\n", names[k], (unsigned long long)sent[k],
                (unsigned long long)received[k], (unsigned long long)dropped[k]);
  for (int k = 1; k < 3; ++k) {
    const double ratio = double(h[k].quantile(0.99)) / double(std::max<int64_t>(1, h[0].quantile(0.99)));
    std::printf("p99 ratio (%s / none): %.3fx (target <= 1.10x: %s); overruns %llu vs %llu\n", names[k], ratio,
                ratio <= 1.1 ? "ok" : "MISSED", (unsigned long long)over[k], (unsigned long long)over[0]);
  }

  // 2. cycle-to-client latency
  size_t payload = 0;
  LatencyHistogram live = live_latency(samples, payload);
  LatencyHistogram bare = beast_latency(samples, payload);
  std::printf("cycle-to-client latency of a %zu-byte vector message on loopback, %d samples each\n", payload, samples);
  std::printf("  %-28s %10s %10s %10s %10s\n", "", "samples", "p50 us", "p99 us", "max us");
  std::printf("  %-28s %10llu %10.1f %10.1f %10.1f\n", "live server (2 ms pump)", (unsigned long long)live.count(),
              live.quantile(0.5) / 1e3, live.quantile(0.99) / 1e3, double(live.max()) / 1e3);
  std::printf("  %-28s %10llu %10.1f %10.1f %10.1f\n", "bare Beast push (floor)", (unsigned long long)bare.count(),
              bare.quantile(0.5) / 1e3, bare.quantile(0.99) / 1e3, double(bare.max()) / 1e3);
  std::printf("ratios to the floor: p50 %.2fx, p99 %.2fx (report only: the server polls the taps every 2 ms)\n",
              double(live.quantile(0.5)) / double(std::max<int64_t>(1, bare.quantile(0.5))),
              double(live.quantile(0.99)) / double(std::max<int64_t>(1, bare.quantile(0.99))));
  return 0;
}
