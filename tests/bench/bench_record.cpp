// Recording, in one run against floors measured in the same run:
//  1. throughput: the messages of every channel of the grasp part (images included) written
//     by the MCAP writer (none, zstd, lz4) against a plain write(2) of the same bytes;
//  2. wake-up latency p99 of a 1 kHz loop (SCHED_FIFO 80 where permitted) with recording on
//     vs off, in one running part whose recorder is paused and resumed (Recorder::pause): each
//     round is four phases, on-off-off-on or off-on-on-off (alternating), so that what the
//     machine does over seconds falls on both sides alike. The first 50 ms of every phase are
//     not counted (the recorder drains and closes its chunk at a pause). A probe, the loop's
//     first module, measures how late each cycle starts (its start - the scheduled time) into
//     the histogram of the phase. The ratio line is the median of the per-round ratios of
//     the p99s (paired_ratio.h). Separate parts per round (the earlier design: a part built,
//     recorded and stopped per 1 s round) spread over 0.29-6.98x and were too wide to judge.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "mca/channels.h"
#include "mca/config.h"
#include "mca/mcap.h"
#include "mca/recorder.h"
#include "mca/stats.h"
#include "paired_ratio.h"

using namespace mca;
using Clock = std::chrono::steady_clock;

namespace {

struct Captured {
  std::vector<uint16_t> channel;
  std::vector<uint64_t> time;
  std::vector<std::string> data;
  size_t bytes = 0;
};

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The grasp part's messages of `seconds` of simulated time, encoded as the recorder does.
Captured capture(double seconds, std::vector<Channel>& channels, double& encode_s) {
  LoadOptions o;
  o.sets = {"hand.heatmap.every_n=0", "vision.overlay.every_n=0"};
  auto part = load_part(std::string(MCA_SOURCE_DIR) + "/config/grasp_part.yaml", o);
  part->use_sim_clock(true);
  ChannelTaps taps(*part, part_channels(*part), size_t(256) << 20);
  channels = taps.channels();
  Captured c;
  part->start();
  encode_s = 0;
  for (double t = 0; t < seconds; t += 0.1) {
    part->run_for(std::chrono::milliseconds(100));
    auto t0 = Clock::now();
    taps.drain([&](const TapMessage& m) {
      c.channel.push_back(uint16_t(m.channel + 1));
      c.time.push_back(uint64_t(m.time.count()));
      c.data.push_back(*m.data);
      c.bytes += m.data->size();
    });
    encode_s += seconds_since(t0);
  }
  part->stop();
  return c;
}

double write_mcap(const Captured& c, const std::vector<Channel>& channels, mcap::Compression comp, const std::string& path,
                  uint64_t& file_bytes) {
  auto t0 = Clock::now();
  mcap::WriterOptions wo;
  wo.compression = comp;
  mcap::Writer w(path, wo);
  for (const auto& ch : channels) w.add_channel(w.add_schema(ch.schema_name, ch.schema_encoding, ch.schema), ch.topic, "json");
  for (size_t i = 0; i < c.data.size(); ++i) w.write(c.channel[i], uint32_t(i), c.time[i], c.time[i], c.data[i].data(), c.data[i].size());
  w.finish();  // fsync included
  file_bytes = w.bytes_written();
  return seconds_since(t0);
}

// The same bytes with plain write(2) calls of up to 4 MiB (the writer's chunk size), then fsync.
double write_plain(const Captured& c, const std::string& path) {
  auto t0 = Clock::now();
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    std::perror(path.c_str());
    std::exit(1);
  }
  std::string buf;
  buf.reserve(size_t(4) << 20);
  auto flush = [&] {
    if (::write(fd, buf.data(), buf.size()) != ssize_t(buf.size())) std::perror("write");
    buf.clear();
  };
  for (const auto& d : c.data) {
    buf += d;
    if (buf.size() >= (size_t(4) << 20)) flush();
  }
  flush();
  ::fsync(fd);
  ::close(fd);
  return seconds_since(t0);
}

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

// The latency loop's first module: how late each cycle starts, into the histogram of the
// phase the main thread set (phase >= 0), or nowhere (a negative marker, unique per gap).
// `seen` acknowledges the phase a cycle used: once it shows the next marker, no cycle writes
// the previous phase's histogram any more (release/acquire), and the main thread reads it.
class WakeProbe : public Module {
 public:
  explicit WakeProbe(std::vector<LatencyHistogram>& h) : hist_(h) {}
  std::atomic<int> phase{-1}, seen{0};
  void sense() override {
    const int p = phase.load(std::memory_order_acquire);
    if (p >= 0) hist_[size_t(p)].record((monotonic_now() - now()).count());
    seen.store(p, std::memory_order_release);
  }
  // Main thread: switches to `p` and returns once a cycle has used it.
  void set_phase(int p) {
    phase.store(p, std::memory_order_release);
    while (seen.load(std::memory_order_acquire) != p) std::this_thread::yield();
  }

 private:
  std::vector<LatencyHistogram>& hist_;
};

void row(const char* name, const LatencyHistogram& h) {
  std::printf("  %-22s %10llu %10.1f %10.1f %10.1f\n", name, (unsigned long long)h.count(), h.quantile(0.5) / 1e3,
              h.quantile(0.99) / 1e3, double(h.max()) / 1e3);
}

// 1. The MCAP writer with each compression against a plain write(2) of the same bytes, in
// rounds; returns one line per compression.
std::vector<bench::PairedLine> measure_writes(const Captured& c, const std::vector<Channel>& channels, const std::string& dir,
                                              const std::string& file, int write_rounds) {
  const std::string plain = dir + "/bench_record_plain.bin";
  // Rounds: the plain write and each writer back to back, so each ratio pairs figures of the
  // same moment of the machine (page cache, disk).
  const mcap::Compression comps[] = {mcap::Compression::kNone, mcap::Compression::kLz4, mcap::Compression::kZstd};
  std::vector<bench::PairedLine> write_lines;
  for (auto comp : comps)
    write_lines.emplace_back(std::string("MCAP writer ") + (*mcap::to_string(comp) ? mcap::to_string(comp) : "uncompressed") +
                                 ", time / write(2)",
                             "ms", std::nullopt);
  uint64_t file_bytes[3] = {0, 0, 0};
  double plain_total = 0, writer_total[3] = {0, 0, 0};
  for (int r = 0; r < write_rounds; ++r) {
    std::fprintf(stderr, "write round %d/%d\n", r + 1, write_rounds);
    for (size_t k = 0; k < 3; ++k) {
      const double plain_s = write_plain(c, plain);
      const double writer_s = write_mcap(c, channels, comps[k], file, file_bytes[k]);
      write_lines[k].add(writer_s * 1e3, plain_s * 1e3);
      plain_total += plain_s;
      writer_total[k] += writer_s;
    }
  }
  std::printf("  %-28s %8.1f MB/s\n", "write(2) of the same bytes", double(c.bytes) / 1e6 * 3 * write_rounds / plain_total);
  for (size_t k = 0; k < 3; ++k)
    std::printf("  MCAP writer, %-16s %8.1f MB/s (file %.1f MB)\n", *mcap::to_string(comps[k]) ? mcap::to_string(comps[k]) : "uncompressed",
                double(c.bytes) / 1e6 * write_rounds / writer_total[k], double(file_bytes[k]) / 1e6);
  std::remove(plain.c_str());
  std::remove(file.c_str());
  return write_lines;
}

}  // namespace

int main(int argc, char** argv) {
  double sim_seconds = 3, latency_seconds = 80, round_seconds = 2;
  int priority = 80;
  int write_rounds = int(bench::kMinRounds);
  std::string dir = "/tmp";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--sim-seconds") == 0 && i + 1 < argc) sim_seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) latency_seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--priority") == 0 && i + 1 < argc) priority = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--round-seconds") == 0 && i + 1 < argc) round_seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--dir") == 0 && i + 1 < argc) dir = argv[++i];
    else if (std::strcmp(argv[i], "--write-rounds") == 0 && i + 1 < argc) write_rounds = std::atoi(argv[++i]);
    else {
      std::printf("Usage: bench_record [--sim-seconds N] [--seconds N] [--round-seconds S] [--priority P] [--write-rounds N] [--dir DIR]\n"
                  "Recording throughput (grasp part, every channel and image, N s of simulated time) vs plain\n"
                  "write(2) of the same bytes into DIR (N rounds, default 7); 1 kHz loop wake-up p99 with\n"
                  "recording on vs off, N s in all (default 80) in rounds of S s (default 2, at least 0.4) of four\n"
                  "phases, the recording paused and resumed (on-off-off-on, off-on-on-off, alternating), the loop\n"
                  "at SCHED_FIFO priority P (default 80, as a 1 kHz loop runs; 0 = normal scheduling; where it\n"
                  "is not permitted the loop runs normally and the part says so).\n");
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  std::vector<Channel> channels;
  double encode_s = 0;
  Captured c = capture(sim_seconds, channels, encode_s);
  std::printf("grasp part, %.0f s simulated: %zu messages on %zu channels, %.1f MB of encoded messages\n", sim_seconds,
              c.data.size(), channels.size(), double(c.bytes) / 1e6);
  std::printf("  encoding (JSON, PNG + base64) on the recorder's thread: %.1f MB/s\n", double(c.bytes) / 1e6 / encode_s);
  const std::string file = dir + "/bench_record.mcap";
  std::vector<bench::PairedLine> write_lines = measure_writes(c, channels, dir, file, write_rounds);

  // 2. wake-up latency with recording on vs off, in one part whose recorder pauses
  if (!(round_seconds >= 0.4)) round_seconds = 0.4;
  const int rounds = std::max(1, int(latency_seconds / round_seconds + 0.5));
  const auto settle = std::chrono::milliseconds(50);
  const auto phase_time = std::chrono::duration<double>(round_seconds / 4) - settle;
  std::printf("1 kHz loop (a probe and 20 modules x 8 elements), %d rounds of %.1f s, each four phases\n"
              "on-off-off-on or off-on-on-off of a running recording (zstd, every channel) paused and resumed;\n"
              "latency = the probe's start - the cycle's scheduled time, the first %lld ms of each phase not counted\n",
              rounds, round_seconds, (long long)settle.count());
  std::vector<LatencyHistogram> phases(size_t(rounds) * 4);
  Part part("latency");
  part.request_realtime(priority > 0);
  part.add_loop("l", LoopConfig{std::chrono::milliseconds(1), priority});
  Group& g = part.add_group("g", "l");
  WakeProbe& probe = g.add<WakeProbe>("probe", phases);
  for (int i = 0; i < 20; ++i) g.add<Tick>("t" + std::to_string(i));
  part.build();
  RecordConfig rc;
  rc.file = file;
  Recorder rec(part, rc);
  part.start();
  rec.start();
  if (!part.rt_warning().empty()) std::fprintf(stderr, "bench_record: %s\n", part.rt_warning().c_str());
  probe.set_phase(-2);  // the loop runs
  auto recording_in = [](int r, int j) { return ((r % 2 == 0) == (j == 0 || j == 3)) ? 1 : 0; };
  for (int r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "latency round %d/%d\n", r + 1, rounds);
    for (int j = 0; j < 4; ++j) {
      const int index = r * 4 + j;
      if (recording_in(r, j)) rec.resume();
      else rec.pause();
      probe.set_phase(-3 - index);
      // The phases are timed windows of the measurement (the loop runs in them on its own
      // clock), not waits for another thread: one sleep each, the fewest wake-ups of the
      // main thread beside the loop it measures.
      std::this_thread::sleep_for(settle);
      probe.set_phase(index);
      std::this_thread::sleep_for(phase_time);
    }
  }
  probe.set_phase(-3 - rounds * 4);  // every phase's histogram is complete
  part.stop();
  rec.stop();
  const uint64_t overruns = part.loop("l")->stats().overruns;
  std::remove(file.c_str());
  LatencyHistogram off, on;
  bench::PairedLine p99("wake-up p99, recording on / off", "us", 1.10);
  for (int r = 0; r < rounds; ++r) {
    LatencyHistogram side[2];
    for (int j = 0; j < 4; ++j) side[recording_in(r, j)].merge(phases[size_t(r * 4 + j)]);
    off.merge(side[0]);
    on.merge(side[1]);
    p99.add(side[1].quantile(0.99) / 1e3, side[0].quantile(0.99) / 1e3);
  }
  std::printf("  %-22s %10s %10s %10s %10s\n", "loop", "cycles", "p50 us", "p99 us", "max us");
  row("recording off", off);
  row("recording on", on);
  std::printf("  (pooled over the rounds); recorded %llu messages, %llu dropped; %llu overruns in the whole run\n", (unsigned long long)rec.messages(),
              (unsigned long long)rec.dropped(), (unsigned long long)overruns);
  std::vector<bench::PairedLine> lines = write_lines;
  lines.push_back(p99);
  return bench::print_paired(lines) == 0 ? 0 : 1;
}
