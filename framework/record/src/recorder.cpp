#include "mca/recorder.h"
#include "mca/thread.h"
#include "mca/time.h"
#include "mca/say.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <map>

namespace mca {

Recorder::Recorder(Part& part, const RecordConfig& config) : part_(part), config_(config) {
  if (!part.built()) throw std::logic_error("Recorder: build the part first");
  const auto compression = mcap::parse_compression(config_.compression);
  if (!compression)
    throw ConfigError(config_.where_of.count("compression") ? config_.where_of.at("compression") : config_.where,
                      unknown_message("compression", config_.compression, " for recording", "none, zstd, lz4"));
  std::vector<Channel> all = part_channels(part);
  check_record_select(all, config_);
  std::vector<Channel> chosen = select_channels(all, config_.select);
  // A file size limit (ulimit -f) is then a write error the recorder reports, not the death
  // of the part by SIGXFSZ.
  signal(SIGXFSZ, SIG_IGN);
  const size_t chunk_bytes = size_t(config_.chunk_mib * 1048576.0);
  const size_t pending = size_t(config_.max_pending_mib * 1048576.0);
  const size_t ring_budget = std::max<size_t>(size_t(1) << 20, pending > 2 * chunk_bytes ? pending - 2 * chunk_bytes : 0);
  taps_ = std::make_unique<ChannelTaps>(part, std::move(chosen), ring_budget);
  const SourceLocation where = record_file_where(config_);
  check_record_target(part, config_.file, where);
  mcap::WriterOptions wo;
  wo.compression = *compression;
  wo.chunk_bytes = std::max<size_t>(1024, chunk_bytes);
  wo.never_over = part_input_files(part);
  try {
    writer_ = std::make_unique<mcap::Writer>(config_.file, wo);
    std::map<std::pair<std::string, std::string>, uint16_t> schemas;
    for (const Channel& c : taps_->channels()) {
      auto key = std::make_pair(c.schema_name, c.schema);
      auto it = schemas.find(key);
      uint16_t sid = it != schemas.end() ? it->second
                                         : (schemas[key] = writer_->add_schema(c.schema_name, c.schema_encoding, c.schema));
      mcap::StringMap md{{"loop", c.loop}, {"kind", c.kind == ChannelKind::kVector ? "vector" : "blackboard"}};
      ids_.push_back(writer_->add_channel(sid, c.topic, c.message_encoding, md));
    }
  } catch (const mcap::Error& e) {
    throw RecordStartError(where, std::string("recording cannot start: ") + e.what() +
                                      (config_.required ? " (record.required is set)" : ""),
                           config_.required);
  }
  offset_ns_ = part.sim_clock() ? 0 : realtime_minus_monotonic_ns();
  taps_->set_stamp_offset(offset_ns_);  // boards' inner timestamps on the log time line
  if (part.sim_clock()) part.add_sim_consumer([this] {
      if (started_.load() && !stopped_.load()) pump();
    });
}

Recorder::~Recorder() {
  try {
    stop();
  } catch (...) {
  }
}

void Recorder::start() {
  if (started_.exchange(true)) return;
  const int64_t start_ns = part_.sim_clock() ? part_.sim_now().count() : monotonic_now().count() + offset_ns_;
  try {
    writer_->add_metadata("mcakit", {{"part", part_.name()},
                                     {"clock", part_.sim_clock() ? "simulated" : "real"},
                                     {"start_time_ns", std::to_string(start_ns)},
                                     {"compression", config_.compression}});
  } catch (const mcap::Error& e) {
    fail(e.what());
  }
  chunk_opened_ = std::chrono::steady_clock::now();
  if (!part_.sim_clock()) thread_ = start_named_thread("mca:rec", [this] { thread_main(); });
}

void Recorder::set_paused(bool on) {
  if (paused_.exchange(on) == on) return;
  // a tap pushes only in cycles at or after its interest: never, or (0) every cycle
  for (size_t t = 0; t < taps_->tap_count(); ++t) taps_->set_interest(t, on ? ChannelTaps::kNever : 0);
  if (on) {
    pauses_.fetch_add(1);
    flush_requested_.store(true);  // what came before the pause reaches the file now
  }
}

void Recorder::pump() {
  if (failed_.load()) {  // what can no longer be written is lost: counted as dropped
    taps_->drain([&](const TapMessage&) { lost_.fetch_add(1, std::memory_order_relaxed); });
    return;
  }
  try {
    const int64_t interval = config_.chunk_interval.count();
    const TapDrain drained = taps_->drain([&](const TapMessage& m) {
      const uint64_t t = uint64_t(m.time.count() + offset_ns_);
      // by log time: deterministic under the simulated clock
      if (writer_->chunk_open() && int64_t(t - writer_->chunk_start_time()) >= interval) writer_->flush_chunk();
      writer_->write(ids_[m.channel], uint32_t(m.sequence), t, t, m.data->data(), m.data->size());
      messages_.fetch_add(1, std::memory_order_relaxed);
    });
    if (!drained.status && !encode_error_said_) {
      say_line("mca: recording: cannot encode " + drained.status.message() + " (counted as dropped)");
      encode_error_said_ = true;
    }
    if (flush_requested_.exchange(false) && writer_->chunk_open()) writer_->flush_chunk();
  } catch (const mcap::Error& e) {
    fail(e.what());
  }
}

void Recorder::thread_main() {
  // Below the loops: with every CPU busy, a loop thread wins over the recorder (whose lag is
  // absorbed by the rings, and at worst counted as drops). Linux: nice is per thread.
  setpriority(PRIO_PROCESS, pid_t(syscall(SYS_gettid)), 10);
  part_.keep_thread_off_loop_cpus();  // and off the CPUs of pinned loops
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(config_.chunk_interval);
  bool was_open = false;
  while (!stop_.load()) {
    pump();
    if (failed_.load()) break;
    const bool open = writer_->chunk_open();
    const auto now = std::chrono::steady_clock::now();
    if (open && !was_open) chunk_opened_ = now;
    was_open = open;
    if (open && now - chunk_opened_ >= interval) {  // a quiet part still reaches the disk in time
      try {
        writer_->flush_chunk();
      } catch (const mcap::Error& e) {
        fail(e.what());
      }
      was_open = false;
    }
    // Not a real-time thread: it polls the lock-free rings (a loop never signals anyone).
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void Recorder::fail(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (!error_.empty()) return;
    error_ = why;
  }
  failed_.store(true);
  say_line("mca: recording to '" + config_.file + "' failed: " + why +
           (config_.required ? "; record.required is set: stopping the part" : "; the part goes on without recording"));
  if (config_.required) kill(getpid(), SIGTERM);
}

std::string Recorder::error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return error_;
}

void Recorder::stop() {
  if (!started_.load() || stopped_.exchange(true)) return;
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  pump();  // what is left in the rings
  if (failed_.load()) return;
  try {
    mcap::StringMap drops{{"total", std::to_string(taps_->total_dropped())}};
    for (size_t i = 0; i < taps_->channels().size(); ++i)
      if (uint64_t d = taps_->dropped(i)) drops[taps_->channels()[i].topic] = std::to_string(d);
    writer_->add_metadata("mcakit.drops", drops);
    if (pauses_.load()) writer_->add_metadata("mcakit.pauses", {{"count", std::to_string(pauses_.load())}});
    writer_->finish();
    chunks_ = writer_->statistics().chunk_count;
    bytes_ = writer_->bytes_written();
  } catch (const mcap::Error& e) {
    fail(e.what());
  }
}

void Recorder::print_summary(std::ostream& out) const {
  out << "record: " << config_.file << ": " << messages() << " messages on " << taps_->channels().size() << " channels";
  if (writer_ && writer_->finished())
    out << ", " << chunks_ << " chunks, " << std::fixed << std::setprecision(2) << double(bytes_) / 1e6 << " MB"
        << std::defaultfloat;
  out << ", " << dropped() << " dropped";
  if (const uint64_t n = pauses_.load()) out << ", paused " << n << (n == 1 ? " time" : " times");
  if (failed()) out << " (failed: " << error() << ")";
  out << "\n";
}

}  // namespace mca
