// The live server against floors measured in the same rounds (paired_ratio.h: at least 7
// rounds; a line is the median of the per-round ratios, with their min-max):
//  1. wake-up latency p99 and overruns of a 1 kHz loop (20 modules x 8 elements) with 4 live
//     clients subscribed to every channel (at the default rate_hz 30, and at 1000: every cycle
//     is sent) vs no client, 3 s each per round (--seconds), the order rotating from round to
//     round. The window opens once the clients have connected and subscribed: their start-up
//     (handshake, advertisements) is not what a running viewer costs. The clients read on
//     threads of their own at nice 10, standing for viewers in other processes (below the
//     loops, like the server's thread).
//     A control in every round: the same loop while a bare Beast server (no mcakit) pushes the
//     bytes and messages the 4 live clients read per second in the every-cycle run to 4 bare
//     clients, placed like them: what that much loopback WebSocket traffic costs the loop on
//     this machine, without the live server.
//     --isolate pins the loop to the last CPU (as a deployed part's `cpu:`); the live server
//     leaves it by itself (Part::keep_thread_off_loop_cpus) and the clients and the control's
//     threads are put on the other CPUs. --busy keeps every CPU busy with a nice-19 spinning
//     process in all configurations: on a VM a halted vCPU wakes when the host gets round to
//     it (0.1 to several ms here), which swamps the loop's wake-up tail unless the CPUs never
//     halt (the VM's counterpart of idle=poll). --realtime: the loop on SCHED_FIFO 80.
//  2. cycle-to-client latency of a vector message on loopback (the loop writes the monotonic
//     time into the vector; the client reads the message and the clock) against a bare Beast
//     WebSocket server pushing a message of the same size stamped the same way, both in
//     every round.
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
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
#include "paired_ratio.h"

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
int g_loop_cpu = -1;  // --isolate: the loop's CPU; the clients and the control keep off it
int g_seconds = 3;    // --seconds: each configuration's window per round

// A client's thread: nice 10 and, with --isolate, off the loop's CPU.
void place_client_thread() {
  setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), 10);
  if (g_loop_cpu < 0) return;
  cpu_set_t s;
  sched_getaffinity(0, sizeof s, &s);
  CPU_CLR(g_loop_cpu, &s);
  if (CPU_COUNT(&s) > 0) sched_setaffinity(0, sizeof s, &s);
}

struct Reader {
  std::unique_ptr<LiveClient> c;
  std::thread t;
  std::atomic<uint64_t> messages{0}, bytes{0};
  Reader(const std::string& url, std::atomic<bool>& stop) : c(std::make_unique<LiveClient>(url)) {
    for (const auto& ch : c->channels()) c->subscribe(ch.id);
    t = std::thread([this, &stop] {
      place_client_thread();
      LiveMessage m;
      while (!stop.load())
        if (c->next(m, std::chrono::milliseconds(50))) {
          messages.fetch_add(1, std::memory_order_relaxed);
          bytes.fetch_add(m.data.size(), std::memory_order_relaxed);
        }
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

struct LoopRun {
  LatencyHistogram wakeup;
  uint64_t overruns = 0, sent = 0, received = 0, dropped = 0, wakeups = 0, bytes = 0;
};

// The control's traffic: a bare Beast server thread pushing `per_s` messages of `size` bytes a
// second to each of 4 clients (in bursts every millisecond), the clients reading on threads of
// their own; all placed as the live server and its clients are. Runs until `stop`.
struct BarePush {
  net::io_context ioc;
  tcp::acceptor acc{ioc, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0)};
  std::atomic<bool> stop{false};
  std::thread server;
  std::vector<std::thread> clients;
  std::atomic<uint64_t> read{0};
  std::atomic<int> connected{0};
  BarePush(uint64_t per_s, size_t size) {
    const int port = acc.local_endpoint().port();
    server = std::thread([this, per_s, size] {
      setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), 10);
      if (g_loop_cpu >= 0) place_client_thread();
      std::vector<std::unique_ptr<websocket::stream<tcp::socket>>> ws;
      for (int i = 0; i < 4; ++i) {
        ws.push_back(std::make_unique<websocket::stream<tcp::socket>>(acc.accept()));
        ws.back()->accept();
        ws.back()->binary(true);
      }
      std::string msg(std::max<size_t>(size, 8), 'x');
      auto next = std::chrono::steady_clock::now();
      double owed = 0;
      beast::error_code ec;
      while (!stop.load() && !ec) {
        next += std::chrono::milliseconds(1);
        std::this_thread::sleep_until(next);
        owed += double(per_s) / 1000.0;
        for (; owed >= 1 && !ec; owed -= 1)
          for (auto& w : ws) w->write(net::buffer(msg), ec);
      }
    });
    for (int i = 0; i < 4; ++i)
      clients.emplace_back([this, port] {
        place_client_thread();
        net::io_context cio;
        websocket::stream<tcp::socket> ws(cio);
        ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), uint16_t(port)));
        ws.handshake("127.0.0.1", "/");
        connected.fetch_add(1);
        beast::flat_buffer buf;
        beast::error_code ec;
        while (!ec) {
          ws.read(buf, ec);
          buf.consume(buf.size());
          read.fetch_add(1, std::memory_order_relaxed);
        }
      });
  }
  ~BarePush() {
    stop.store(true);
    server.join();  // closing its sockets ends the clients' reads
    for (auto& c : clients) c.join();
  }
};

// A window of the 1 kHz loop with 4 clients subscribed to everything at `rate` (0: no server).
int g_priority = 0;  // --realtime: the loop on SCHED_FIFO, as a deployed part runs (mca run --realtime)

// rate < 0: the control (no live server; `bare` pushes instead).
LoopRun loop_round(double rate, uint64_t bare_per_s = 0, size_t bare_size = 0) {
  Part part("latency");
  LoopConfig lc{std::chrono::milliseconds(1), g_priority};
  lc.cpu = g_loop_cpu;
  part.add_loop("l", lc);
  part.request_realtime(g_priority > 0);
  Group& g = part.add_group("g", "l");
  for (int i = 0; i < 20; ++i) g.add<Tick>("t" + std::to_string(i));
  part.build();
  std::unique_ptr<LiveServer> server;
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<Reader>> readers;
  if (rate > 0) {
    LiveConfig cfg;
    cfg.port = 0;
    cfg.rate_hz = rate;
    server = std::make_unique<LiveServer>(part, cfg);
  }
  std::unique_ptr<BarePush> bare;
  if (rate < 0) bare = std::make_unique<BarePush>(bare_per_s, bare_size);
  part.start();
  if (server) {
    server->start();
    for (int c = 0; c < 4; ++c) readers.push_back(std::make_unique<Reader>(server->url(), stop));
  }
  if (bare)
    while (bare->connected.load() < 4) std::this_thread::yield();
  // The window: 1 s from here, after the clients connected and subscribed (their start-up,
  // the handshakes and advertisements, is not what a running viewer costs).
  const LatencyHistogram before = part.loop("l")->stats().wakeup;
  const uint64_t overruns_before = part.loop("l")->stats().overruns;
  part.run_for(std::chrono::seconds(g_seconds));
  const LatencyHistogram window = part.loop("l")->stats().wakeup.since(before);
  const uint64_t overruns = part.loop("l")->stats().overruns - overruns_before;
  part.stop();
  LoopRun out;
  if (bare) {
    out.received = bare->read.load();
    bare.reset();
  }
  if (server) {
    stop.store(true);
    for (auto& rd : readers) out.received += rd->messages.load(), out.bytes += rd->bytes.load();
    readers.clear();
    out.sent = server->messages_sent();
    out.dropped = server->dropped() + server->tap_dropped();
    out.wakeups = server->wakeups();
    server->stop();
  }
  out.wakeup = window;
  out.overruns = overruns;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 11;  // on the 2-vCPU VM the median of 7 rounds' p99 ratios moved by +-10 % between runs
  int samples = 500;
  bool isolate = false, busy = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) rounds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--samples") == 0 && i + 1 < argc) samples = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--realtime") == 0) g_priority = 80;
    else if (std::strcmp(argv[i], "--isolate") == 0) isolate = true;
    else if (std::strcmp(argv[i], "--busy") == 0) busy = true;
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc && std::atoi(argv[i + 1]) > 0) g_seconds = std::atoi(argv[++i]);
    else {
      std::printf("Usage: bench_live [--rounds N (11)] [--samples N per round (500)] [--seconds S (3)] [--realtime] [--isolate] [--busy]\n"
                  "In N rounds (fewer than 7 count as missed targets), each measuring subject and floor together:\n"
                  "1 kHz loop wake-up p99 and overruns with 4 live clients subscribed to everything (30/s per channel,\n"
                  "and every cycle) vs no client, S s each after the clients connected; cycle-to-client latency of a vector message vs a bare\n"
                  "Beast push of the same size. Lines: the median of the per-round ratios, with their min-max.\n"
                  "A control per round: the loop while a bare Beast server pushes the messages and bytes per second the\n"
                  "live clients read in the every-cycle run to 4 bare clients (no mcakit server).\n"
                  "--realtime: the measured loop on SCHED_FIFO priority 80 (root or CAP_SYS_NICE), as mca run --realtime.\n"
                  "--isolate: the loop pinned to the last CPU (cpu: in a config); the server leaves it by itself, the\n"
                  "  clients are put on the other CPUs.\n"
                  "--busy: a nice-19 spinning process per CPU in every configuration, so that no vCPU halts (on a VM a\n"
                  "  halted vCPU wakes when the host gets round to it, which swamps the wake-up tail).\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  cpu_set_t allowed;
  sched_getaffinity(0, sizeof allowed, &allowed);
  if (isolate) {
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &allowed)) g_loop_cpu = c;
    if (CPU_COUNT(&allowed) < 2) {
      std::fprintf(stderr, "bench_live: --isolate needs two CPUs or more\n");
      return 2;
    }
  }
  std::vector<pid_t> spinners;
  if (busy)
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (!CPU_ISSET(c, &allowed)) continue;
      const pid_t pid = fork();
      if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        setpriority(PRIO_PROCESS, 0, 19);
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(c, &one);
        sched_setaffinity(0, sizeof one, &one);
        for (volatile uint64_t n = 0;; n = n + 1) {
        }
      }
      if (pid > 0) spinners.push_back(pid);
    }
  const char* names[4] = {"no client", "4 clients, 30/s per channel", "4 clients, every cycle", "control: bare Beast push"};
  const double rates[3] = {0, 30, 1000};
  bench::PairedLine p99_30("wake-up p99, 4 clients 30/s per ch / none", "us", 1.10);
  bench::PairedLine p99_all("wake-up p99, 4 clients every cycle / none", "us", 1.10);
  bench::PairedLine p99_bare("control: the every-cycle traffic, bare / none", "us", std::nullopt);
  bench::PairedLine p99_vs_bare("wake-up p99, 4 clients every cycle / control", "us", std::nullopt);
  bench::PairedLine over_30("overruns/s, 4 clients 30/s per ch - none", "", std::nullopt, bench::PairedLine::Compare::kDifference);
  bench::PairedLine over_all("overruns/s, 4 clients every cycle - none", "", std::nullopt, bench::PairedLine::Compare::kDifference);
  bench::PairedLine lat50("cycle-to-client p50, live / bare Beast", "us", std::nullopt);
  bench::PairedLine lat99("cycle-to-client p99, live / bare Beast", "us", std::nullopt);
  LatencyHistogram h[4], live_all, bare_all;
  uint64_t over[4] = {0, 0, 0, 0}, sent[4] = {0, 0, 0, 0}, received[4] = {0, 0, 0, 0}, dropped[4] = {0, 0, 0, 0},
           wakeups[4] = {0, 0, 0, 0};
  size_t payload = 0;
  std::printf("%d rounds; per round: %d s of a 1 kHz loop (20 modules x 8 elements) each with no client, with 4 live\n"
              "clients subscribed to every channel at the default rate (30/s per channel) and at 1000/s (every cycle),\n"
              "in an order that rotates from round to round; then %d cycle-to-client samples of the live server and\n"
              "of a bare Beast push (the order alternating)\n",
              rounds, g_seconds, samples);
  for (int r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "round %d/%d\n", r + 1, rounds);
    LoopRun run[4];
    for (int j = 0; j < 3; ++j) {
      const int k = (j + r) % 3;
      run[k] = loop_round(rates[k]);
    }
    const uint64_t per_client = run[2].received / 4 / uint64_t(g_seconds);  // a second's worth
    run[3] = loop_round(-1, per_client, per_client ? size_t(run[2].bytes / run[2].received) : 8);
    for (int k = 0; k < 4; ++k) {
      h[k].merge(run[k].wakeup);
      over[k] += run[k].overruns;
      sent[k] += run[k].sent;
      received[k] += run[k].received;
      dropped[k] += run[k].dropped;
      wakeups[k] += run[k].wakeups;
    }
    const double floor99 = double(run[0].wakeup.quantile(0.99)) / 1e3;
    p99_30.add(double(run[1].wakeup.quantile(0.99)) / 1e3, floor99);
    p99_all.add(double(run[2].wakeup.quantile(0.99)) / 1e3, floor99);
    p99_bare.add(double(run[3].wakeup.quantile(0.99)) / 1e3, floor99);
    p99_vs_bare.add(double(run[2].wakeup.quantile(0.99)) / 1e3, double(run[3].wakeup.quantile(0.99)) / 1e3);
    over_30.add(double(run[1].overruns), double(run[0].overruns));
    over_all.add(double(run[2].overruns), double(run[0].overruns));
    LatencyHistogram live, bare;
    if (r % 2 == 0) {  // round 0: live first, which learns the message's size
      live = live_latency(samples, payload);
      bare = beast_latency(samples, payload);
    } else {
      bare = beast_latency(samples, payload);
      live = live_latency(samples, payload);
    }
    live_all.merge(live);
    bare_all.merge(bare);
    lat50.add(double(live.quantile(0.5)) / 1e3, double(bare.quantile(0.5)) / 1e3);
    lat99.add(double(live.quantile(0.99)) / 1e3, double(bare.quantile(0.99)) / 1e3);
  }
  std::printf("\ntotals over all rounds\n  %-28s %10s %10s %10s %10s %10s\n", "loop", "cycles", "p50 us", "p99 us", "max us",
              "overruns");
  for (int k = 0; k < 4; ++k) row(names[k], h[k], over[k]);
  for (int k = 1; k < 3; ++k)
    std::printf("  %s: the server sent %llu data messages (the clients read %llu frames, time messages included), "
                "%llu dropped, woken %llu times by the loop\n",
                names[k], (unsigned long long)sent[k], (unsigned long long)received[k], (unsigned long long)dropped[k],
                (unsigned long long)wakeups[k]);
  std::printf("cycle-to-client latency of a %zu-byte vector message on loopback\n", payload);
  std::printf("  %-28s %10s %10s %10s %10s\n", "", "samples", "p50 us", "p99 us", "max us");
  std::printf("  %-28s %10llu %10.1f %10.1f %10.1f\n", "live server (wake-up)", (unsigned long long)live_all.count(),
              live_all.quantile(0.5) / 1e3, live_all.quantile(0.99) / 1e3, double(live_all.max()) / 1e3);
  std::printf("  %-28s %10llu %10.1f %10.1f %10.1f\n", "bare Beast push (floor)", (unsigned long long)bare_all.count(),
              bare_all.quantile(0.5) / 1e3, bare_all.quantile(0.99) / 1e3, double(bare_all.max()) / 1e3);
  std::printf("  control: 4 bare clients read %llu messages in all\n", (unsigned long long)received[3]);
  std::printf("placement: loop %s, %s, %s\n", g_loop_cpu >= 0 ? ("pinned to CPU " + std::to_string(g_loop_cpu)).c_str() : "on any CPU",
              g_priority > 0 ? "SCHED_FIFO 80" : "normal scheduling", busy ? "every CPU kept busy (nice 19)" : "CPUs idle between cycles");
  const int missed = bench::print_paired({p99_30, p99_all, p99_bare, p99_vs_bare, over_30, over_all, lat50, lat99});
  for (pid_t p : spinners) kill(p, SIGKILL), waitpid(p, nullptr, 0);
  return missed == 0 ? 0 : 1;
}
