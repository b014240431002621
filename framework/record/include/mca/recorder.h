// Recorder: writes the channels of a running part (mca/channels.h) into an MCAP file.
//
//   auto rec = std::make_unique<mca::Recorder>(part, mca::record_config(part));  // built, not started
//   part.start(); rec->start();
//   ... part runs ...
//   part.stop(); rec->stop();   // drains what is left, writes drops and the index
//
// The loops hand their values through the channel taps' lock-free rings only; the recorder
// encodes and writes on a thread of its own (real clock) or, under the simulated clock, on
// the calling thread after every cycle (deterministic: nothing dropped for want of time).
// Memory is bounded by RecordConfig::max_pending_mib; what does not fit is dropped and counted
// per channel (the summary, and the file's "mcakit.drops" Metadata record). A chunk reaches the
// file every chunk_interval or chunk_mib, so a killed part loses at most the last chunk. When
// the file cannot be written (disk full, file gone), the recorder says so once and stops
// recording while the part goes on; with `required` it raises SIGTERM so that the part stops.
// Log times: virtual time under the simulated clock (t = 0 at the start), else the wall clock
// (ns since the epoch) of each cycle.
#pragma once
#include <atomic>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mca/channels.h"
#include "mca/mcap.h"
#include "mca/part.h"
#include "mca/record_config.h"

namespace mca {

// A recording that cannot start: its file cannot be created or written (a missing directory,
// a directory, no permission, /dev/full). A ConfigError at the `record:` entry's file:line;
// exit_code() is the one the part ends with: 5 with record.required (a required recording
// failed), else 1 (like any configuration error).
class RecordStartError : public ConfigError {
 public:
  RecordStartError(const SourceLocation& where, const std::string& message, bool required)
      : ConfigError(where, message), required_(required) {}
  int exit_code() const { return required_ ? 5 : 1; }

 private:
  bool required_;
};

class Recorder {
 public:
  // Selects the channels (a select pattern that matches none is a ConfigError at its
  // location, listing the topics), attaches the taps and creates the file: a target that is
  // not a regular file or is one of the part's input files is a ConfigError, a file that
  // cannot be created or written a RecordStartError, both at the record file's location.
  // `part` must be built and not yet started, and outlive the recorder's use.
  Recorder(Part& part, const RecordConfig& config);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // After part.start(): the recording starts (its thread on the real clock).
  void start();
  // After part.stop(): drains, writes the drops and the index, closes the file. Idempotent.
  void stop();
  // Any thread, while recording: pause() stops the loops handing values to the recorder (the
  // recording has a gap; nothing is counted as dropped); what they handed over before is still
  // written, and its chunk reaches the file at the recorder's next drain (it does not wait for
  // chunk_interval). resume() takes the next cycles up again. Both are lock-free and idempotent;
  // the summary and the file's "mcakit.pauses" Metadata record say how often it paused.
  void pause() { set_paused(true); }
  void resume() { set_paused(false); }
  bool paused() const { return paused_.load(); }

  const std::vector<Channel>& channels() const { return taps_->channels(); }
  const std::string& file() const { return config_.file; }
  uint64_t messages() const { return messages_.load(); }
  // Messages lost: not taken by the rings, failed to encode, or after a write error.
  uint64_t dropped() const { return taps_->total_dropped() + lost_.load(); }
  bool failed() const { return failed_.load(); }
  std::string error() const;  // the first write error, or ""
  // One line: "record: FILE: N messages on C channels, K chunks, B MB, D dropped".
  void print_summary(std::ostream& out) const;

 private:
  void pump();  // drain the taps into the writer (the recording thread or the sim consumer)
  void fail(const std::string& why);
  void thread_main();
  void set_paused(bool on);

  Part& part_;
  RecordConfig config_;
  std::unique_ptr<ChannelTaps> taps_;
  std::unique_ptr<mcap::Writer> writer_;
  std::vector<uint16_t> ids_;  // MCAP channel id per tap channel
  int64_t offset_ns_ = 0;      // added to cycle times: wall clock on the real clock
  std::thread thread_;
  std::atomic<bool> stop_{false}, started_{false}, stopped_{false}, failed_{false};
  std::atomic<bool> paused_{false}, flush_requested_{false};
  std::atomic<uint64_t> messages_{0}, lost_{0}, pauses_{0};
  mutable std::mutex error_mutex_;  // error_ only; never touched by a loop
  std::string error_;
  bool encode_error_said_ = false;  // an encoder error is said once
  uint64_t chunks_ = 0, bytes_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_{};
};

}  // namespace mca
