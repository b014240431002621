// The I/O side of gripper.Wsg50: a thread that owns the TCP connection to a WSG 50, keeps the
// gripper's state current through its automatic updates (width, speed, force, grasping and
// system state), turns the loop's commands into protocol commands, and holds the gripper in
// the configured safe state while its state is stale or the device faults. The loop side
// (post_command, take_state, the atomics) never blocks or allocates: commands and state cross
// through preallocated mailboxes, and an eventfd wakes the thread for a new command.
//
// Safe state: entered on a failed connection or a disconnect, a reply timeout or silence, a
// bad CRC (a lost reply may have been a command's), state older than max_state_age, an error
// reply of the device, and a fast stop. The safe action (stop, keep, open) is sent once on
// entry (after the reconnect when the link is down); while safe, no motion of the loop's is
// sent, only stop and the fast-stop acknowledgement. The link leaves the safe state after
// recover_ms of fresh state without a fault; a command given meanwhile is not replayed (the
// loop gives it again), and "follow" moves only on state measured after the recovery.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "gripper/gripper_interface.h"
#include "gripper/wsg50_protocol.h"
#include "mca/edge.h"

namespace mca::gripper {

// Why the link is in its safe state (SO `fault`).
enum class LinkFault { kNone = 0, kConnectFailed, kDisconnected, kTimeout, kBadCrc, kStale, kDeviceError, kFastStop };
const char* to_string(LinkFault f);

struct LinkConfig {
  std::string name = "gripper";  // for stderr
  std::string host = "127.0.0.1";
  int port = 1000;
  int timeout_ms = 300, backoff_ms = 50, max_backoff_ms = 2000, update_period_ms = 10, recover_ms = 100;
  double max_state_age_ms = 100;
  SafeAction safe_action = SafeAction::kStop;
  double open_width = 110, safe_speed = 50, deadband = 0.2;
  bool home_on_connect = true;
};

struct LinkState {  // one message of the state mailbox
  double opening, speed, force, grasp_state, system_state, last_error, stamp_ns, updates;
};

struct LinkCounters {
  std::atomic<uint64_t> updates{0}, commands{0}, replies{0}, answered{0}, error_replies{0}, crc_errors{0}, timeouts{0}, reconnects{0},
      fast_stops{0}, safe_entries{0};
  std::atomic<int> connected{0}, safe{0}, fast_stop{0}, fault{0}, last_error{0};
  std::atomic<double> round_trip_ms{-1};
};

class Wsg50Link {
 public:
  Wsg50Link();
  ~Wsg50Link();
  void start(const LinkConfig& c);  // throws std::runtime_error when the host does not resolve
  void stop();                      // returns within about one poll slice
  // Loop side, real-time safe.
  void post_command(double opening, double speed, double force_limit, double command);
  bool take_state(LinkState& out);  // true when a new state arrived since the last call
  const LinkCounters& counters() const { return n_; }
  double max_state_age_ms() const { return cfg_.max_state_age_ms; }

 private:
  void io_main();
  int open_socket();
  LinkFault session(int fd);
  bool handle(const wsg::Packet& p, int64_t now);
  void on_value(const wsg::Packet& p, int64_t now);
  bool on_motion(const wsg::Packet& p);
  bool process_commands(int64_t now);
  bool send(uint8_t id, const uint8_t* payload, size_t n);
  bool send_motion(uint8_t id, double width, double speed);
  void enter_safe(LinkFault why);
  bool apply_safe_action();
  void device_error(uint16_t status, uint8_t id);
  void publish_state();
  void say(const std::string& what);

  LinkConfig cfg_;
  std::array<uint8_t, 16> addr_{};  // sockaddr_in
  Mailbox cmd_box_, state_box_;
  int wake_fd_ = -1, fd_ = -1;
  std::thread io_;
  std::atomic<bool> stop_{false};
  LinkCounters n_;
  // I/O thread only
  wsg::Decoder dec_;
  std::array<uint8_t, wsg::kMaxPacket> tx_{};
  std::array<int64_t, 256> awaiting_{};  // send time (ns) of a command whose first reply is due
  LinkState st_{};
  double cmd_[4] = {110, 50, 20, 0};
  bool have_cmd_ = false, follow_valid_ = false, homed_ = false, homing_ = false, pending_safe_ = false;
  bool homed_once_ = false, stopping_ = false;
  int last_mode_ = -1;
  double follow_target_ = 0, sent_force_ = -1;
  int64_t fresh_since_ = 0;
  uint64_t crc_seen_ = 0;
  LinkFault said_fault_ = LinkFault::kNone;
  int said_error_ = 0;
};

}  // namespace mca::gripper
