// Recording, in one run against floors measured in the same run:
//  1. throughput: the messages of every channel of the grasp part (images included) written
//     by the MCAP writer (none, zstd, lz4) against a plain write(2) of the same bytes;
//  2. wake-up latency p99 of a 1 kHz loop (SCHED_FIFO 80 where permitted) with recording on
//     vs off (1 s rounds, the order alternating, 40 of each). Each ratio line is the median of
//     its per-round ratios (paired_ratio.h). The p99 of a round is its 10th-worst wake-up,
//     which the machine's own blips decide; on a 2-vCPU VM 10 rounds spread over 0.02-12x and
//     could not be judged, 40 rounds at FIFO priority narrowed the median's interval to
//     1.00-1.19x (4 s rounds, 10 of them, gave 0.48-1.58x).
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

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

void row(const char* name, const LatencyHistogram& h, uint64_t overruns) {
  std::printf("  %-22s %10llu %10.1f %10.1f %10.1f %10llu\n", name, (unsigned long long)h.count(), h.quantile(0.5) / 1e3,
              h.quantile(0.99) / 1e3, double(h.max()) / 1e3, (unsigned long long)overruns);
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
  double sim_seconds = 3, latency_seconds = 40, round_seconds = 1;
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
                  "recording on vs off, N s each (default 40) in alternating rounds of S s (default 1), the loop\n"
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

  // 2. wake-up latency with recording on vs off
  if (!(round_seconds >= 1)) round_seconds = 1;
  const int rounds = std::max(1, int(latency_seconds / round_seconds + 0.5));
  std::printf("1 kHz loop (20 modules x 8 elements), %.0f s each with and without recording (zstd, every\n"
              "channel), in %d rounds of %.0f s whose order alternates; latency = wake-up time - scheduled time\n",
              rounds * round_seconds, rounds, round_seconds);
  LatencyHistogram off, on;
  bench::PairedLine p99("wake-up p99, recording on / off", "us", 1.10);
  uint64_t off_over = 0, on_over = 0, messages = 0, dropped = 0;
  for (int r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "latency round %d/%d\n", r + 1, rounds);
    LatencyHistogram round[2];
    for (int k = 0; k < 2; ++k) {
      const int recording = (r + k) % 2;
      Part part("latency");
      part.request_realtime(priority > 0);
      part.add_loop("l", LoopConfig{std::chrono::milliseconds(1), priority});
      Group& g = part.add_group("g", "l");
      for (int i = 0; i < 20; ++i) g.add<Tick>("t" + std::to_string(i));
      part.build();
      std::unique_ptr<Recorder> rec;
      if (recording) {
        RecordConfig rc;
        rc.file = file;
        rec = std::make_unique<Recorder>(part, rc);
      }
      part.start();
      if (rec) rec->start();
      if (r == 0 && k == 0 && !part.rt_warning().empty()) std::fprintf(stderr, "bench_record: %s\n", part.rt_warning().c_str());
      part.run_for(std::chrono::duration_cast<Duration>(std::chrono::duration<double>(round_seconds)));
      part.stop();
      if (rec) {
        rec->stop();
        messages += rec->messages();
        dropped += rec->dropped();
      }
      round[recording].merge(part.loop("l")->stats().wakeup);
      (recording ? on_over : off_over) += part.loop("l")->stats().overruns;
    }
    off.merge(round[0]);
    on.merge(round[1]);
    p99.add(round[1].quantile(0.99) / 1e3, round[0].quantile(0.99) / 1e3);
  }
  std::remove(file.c_str());
  std::printf("  %-22s %10s %10s %10s %10s %10s\n", "loop", "cycles", "p50 us", "p99 us", "max us", "overruns");
  row("recording off", off, off_over);
  row("recording on", on, on_over);
  std::printf("  recorded %llu messages, %llu dropped\n", (unsigned long long)messages, (unsigned long long)dropped);
  std::vector<bench::PairedLine> lines = write_lines;
  lines.push_back(p99);
  return bench::print_paired(lines) == 0 ? 0 : 1;
}
