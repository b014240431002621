// The WSG 50 driver's command round trip against its floor from the same run: a command given
// on the loop's CI (a new force limit) until the gripper's reply shows on SO (the mailbox, the
// I/O thread's wake-up, the socket both ways, the simulator), against a bare socket that
// sends the same bytes to the same simulator and reads its reply.
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include "gripper/wsg50_protocol.h"
#include "gripper/wsg50_sim.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "ratio_report.h"

using namespace mca;
using namespace mca::gripper;

namespace {

struct DriverBench {
  Wsg50Simulator sim{Wsg50SimConfig{}};
  Part part{"bench"};
  Module* drv = nullptr;
  size_t force, answered;
  TimePoint t{0};
  DriverBench() {
    sim.start();
    part.add_loop("hand", LoopConfig{std::chrono::milliseconds(5)});
    drv = &part.add_group("hand", "hand").add("gripper", Registry::instance().find_module("gripper.Wsg50")->make(), "gripper.Wsg50");
    part.set_initial_parameter("hand.gripper.address", sim.address());
    part.set_initial_parameter("hand.gripper.update_period_ms", "1000");  // few updates: the replies are the commands'
    part.use_sim_clock(true);
    part.build();
    force = *drv->ci().find("force_limit");
    answered = *drv->so().find("answered");
    part.start();
    t = part.sim_now();
    const size_t updates = *drv->so().find("updates");
    for (int i = 0; i < 5000 && drv->so()[updates] < 1; ++i) {  // connected: the first state arrived
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      cycle();
    }
    if (drv->so()[updates] < 1) throw std::runtime_error("bench_wsg50: the driver did not connect");
  }
  ~DriverBench() {
    part.stop();
    sim.stop();
  }
  void cycle() { part.loop("hand")->run_cycle(t += std::chrono::milliseconds(5)); }
};

void BM_DriverCommandRoundTrip(benchmark::State& s) {
  static DriverBench b;
  double f = 10;
  for (auto _ : s) {
    const double before = b.drv->so()[b.answered];
    f = f == 10 ? 11 : 10;
    b.drv->ci().set(b.force, f);
    b.cycle();
    while (b.drv->so()[b.answered] == before) {  // the loop's next cycles, without hogging a CPU the I/O needs
      std::this_thread::yield();
      b.cycle();
    }
  }
}

struct BareBench {
  Wsg50Simulator sim{Wsg50SimConfig{}};
  int fd = -1;
  BareBench() {
    sim.start();
    fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(uint16_t(sim.port()));
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("bench_wsg50: cannot connect");
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  }
  ~BareBench() {
    close(fd);
    sim.stop();
  }
};

void BM_BareSocketRoundTrip(benchmark::State& s) {
  static BareBench b;
  uint8_t pkt[2][16], reply[64];
  size_t n = 0;
  for (int i = 0; i < 2; ++i) {
    uint8_t pl[4];
    wsg::put_f32(pl, i ? 11.0f : 10.0f);
    n = wsg::encode(wsg::kSetForceLimit, pl, 4, pkt[i], sizeof pkt[i]);
  }
  int k = 0;
  for (auto _ : s) {
    if (send(b.fd, pkt[k ^= 1], n, MSG_NOSIGNAL) != ssize_t(n)) s.SkipWithError("send failed");
    size_t got = 0;
    while (got < 10) {  // header, status, CRC
      ssize_t r = read(b.fd, reply + got, sizeof reply - got);
      if (r <= 0) {
        s.SkipWithError("read failed");
        break;
      }
      got += size_t(r);
    }
  }
}

}  // namespace

BENCHMARK(BM_DriverCommandRoundTrip)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BareSocketRoundTrip)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  using mca::bench::Ratio;
  std::vector<Ratio> r = {
      {"WSG 50 command round trip: driver vs bare socket", "BM_DriverCommandRoundTrip", "BM_BareSocketRoundTrip", 0.0},
  };
  return mca::bench::run_with_ratios(argc, argv, r);
}
