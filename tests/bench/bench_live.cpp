// The live server, in one run against floors measured in the same run:
//  1. wake-up latency p99 and overruns of a 1 kHz loop (20 modules x 8 elements) with 4 live
//     clients subscribed to every channel (rate_hz 1000: every cycle is due) vs no client,
//     in alternating 1 s rounds;
//  2. cycle-to-client latency of a vector message on loopback (the loop writes the monotonic
//     time into the vector; the client reads the message and the clock) against a bare Beast
//     WebSocket server pushing a message of the same size stamped the same way.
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
  std::printf("1 kHz loop (20 modules x 8 elements), %.0f s each with 4 live clients subscribed to every channel\n"
              "(rate_hz 1000: every cycle is sent) and with none, alternating 1 s rounds\n", seconds);
  LatencyHistogram off, on;
  uint64_t off_over = 0, on_over = 0, received = 0, dropped = 0, sent = 0;
  const int rounds = std::max(1, int(seconds + 0.5));
  for (int r = 0; r < rounds; ++r) {
    for (int clients = 0; clients < 2; ++clients) {
      Part part("latency");
      part.add_loop("l", LoopConfig{std::chrono::milliseconds(1)});
      Group& g = part.add_group("g", "l");
      for (int i = 0; i < 20; ++i) g.add<Tick>("t" + std::to_string(i));
      part.build();
      std::unique_ptr<LiveServer> server;
      std::atomic<bool> stop{false};
      std::vector<std::unique_ptr<Reader>> readers;
      if (clients) {
        LiveConfig cfg;
        cfg.port = 0;
        cfg.rate_hz = 1000;
        server = std::make_unique<LiveServer>(part, cfg);
      }
      part.start();
      if (server) {
        server->start();
        for (int k = 0; k < 4; ++k) readers.push_back(std::make_unique<Reader>(server->url(), stop));
      }
      part.run_for(std::chrono::seconds(1));
      part.stop();
      if (server) {
        stop.store(true);
        for (auto& rd : readers) received += rd->messages.load();
        readers.clear();
        sent += server->messages_sent();
        dropped += server->dropped() + server->tap_dropped();
        server->stop();
      }
      (clients ? on : off).merge(part.loop("l")->stats().wakeup);
      (clients ? on_over : off_over) += part.loop("l")->stats().overruns;
    }
  }
  std::printf("  %-28s %10s %10s %10s %10s %10s\n", "loop", "cycles", "p50 us", "p99 us", "max us", "overruns");
  row("no client", off, off_over);
  row("4 clients, every channel", on, on_over);
  std::printf("  the server sent %llu messages (%llu received), %llu dropped\n", (unsigned long long)sent,
              (unsigned long long)received, (unsigned long long)dropped);
  const double ratio = double(on.quantile(0.99)) / double(std::max<int64_t>(1, off.quantile(0.99)));
  std::printf("p99 ratio (4 clients / none): %.3fx (target <= 1.10x: %s); overruns %llu vs %llu\n", ratio,
              ratio <= 1.1 ? "ok" : "MISSED", (unsigned long long)on_over, (unsigned long long)off_over);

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
