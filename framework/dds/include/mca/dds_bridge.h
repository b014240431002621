// mcakit::dds: a part's `remote:` block (mca/remote.h) on Eclipse Cyclone DDS, as ROS 2 sees
// it: topic "rt/" + the ROS name, types std_msgs::msg::dds_::Float64MultiArray_ etc. (IDL in
// framework/dds/idl), keyless, XCDR1 little-endian, ROS 2 default QoS unless configured, and
// USER_DATA on every endpoint.
//
// The loops never call DDS: publications are taps whose values a publishing thread of the
// bridge writes; subscriptions are RemoteInput modules whose mailboxes Cyclone's listener
// thread fills (wrong-sized samples and samples with NaN or infinities are counted, never
// delivered). Which interface and peers: CYCLONEDDS_URI (config/dds/loopback.xml for tests).
#pragma once
#include <iosfwd>
#include <memory>
#include <string>

#include "mca/time.h"

namespace mca {

class Part;

class DdsBridge {
 public:
  // `part` is built and not started; creates the participant on the configured domain, the
  // topics, readers and writers, and attaches the publication taps. Throws ConfigError for a
  // part whose remote block does not check (check_remote) and std::runtime_error when DDS
  // refuses (the message says why).
  explicit DdsBridge(Part& part);
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  void start();  // the publishing thread; after Part::start()
  void stop();   // before Part::stop() returns the modules to rest (idempotent)
  // Before start(): whether the publishing thread polls around the moment a sample is due
  // (default) or only sleeps until the loop's futex wake (for comparisons).
  void set_polling(bool on);
  void print_summary(std::ostream& out) const;
  // Samples written per publication index, for tests.
  uint64_t written(size_t publication) const;
  // How the publishing thread met its samples: polling around the due moment, or after a sleep.
  struct HandOver {
    uint64_t polled = 0, woken = 0;
  };
  HandOver hand_over() const;
  // True once every publication has a matched reader and every subscription a matched writer.
  bool all_matched() const;
  // Matched publishers of subscription i (any thread).
  int publishers(size_t subscription) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mca
