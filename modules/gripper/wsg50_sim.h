// A WSG 50 gripper at its protocol (wsg50_protocol.h), served on 127.0.0.1 for the driver's
// tests, its benchmark and tools/wsg50_sim. One client at a time.
// Finger model: the opening moves toward its goal at the commanded speed (clamped to
// max_speed); a part of `part_width` (0: none) sits between the fingers and is compliant
// (`part_stiffness` N/mm): closing past its width builds force k * (part_width - opening), and
// the fingers stop where that force reaches the force limit. A grasp closes until it holds
// the part at the force limit (E_SUCCESS) or closes fully without one (no part found,
// E_CMD_FAILED); a pre-position that the part blocks ends E_AXIS_BLOCKED. Motions before
// homing are refused (E_NOT_INITIALIZED), and any motion during a fast stop (E_ACCESS_DENIED)
// until it is acknowledged.
// Faults (set_fault): drop the connection (once), delay every reply by delay_ms, a bad CRC on
// every n-th packet sent, an error reply (error_code) to the next n motion commands, a fast
// stop (once, as from the device's emergency input).
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace mca::gripper {

enum class Wsg50Fault { kNone, kDrop, kDelay, kBadCrc, kErrorReply, kFastStop };
const char* to_string(Wsg50Fault f);
bool parse_fault(const std::string& s, Wsg50Fault& f);  // "none", "drop", "delay", "crc", "error", "fast_stop"

struct Wsg50SimConfig {
  int port = 0;                 // 0 picks a free one
  double max_width = 110;       // mm
  double max_speed = 420;       // mm/s
  double part_width = 0;        // mm; 0: no part
  double part_stiffness = 4;    // N/mm
  double force_limit = 20;      // N, until the host sets one
  int delay_ms = 300;           // reply delay of the kDelay fault
  uint16_t error_code = 18;     // E_CMD_FAILED
  int tick_ms = 2;              // motion model step
};

class Wsg50Simulator {
 public:
  explicit Wsg50Simulator(Wsg50SimConfig c);
  ~Wsg50Simulator();
  void start();  // throws std::runtime_error
  void stop();
  std::string address() const;  // "tcp:127.0.0.1:PORT"
  int port() const { return port_; }
  void set_part(double width_mm);
  void set_fault(Wsg50Fault f, int n = 1);
  struct Snapshot {
    double width, speed, force, force_limit;
    int grasp_state;
    bool homed, fast_stopped;
    uint64_t connections, commands, crc_errors_in, faults_injected;
  };
  Snapshot snapshot() const;

 private:
  struct Session;
  void run();
  void serve(int fd);
  bool receive(Session& s);
  void handle(Session& s, uint8_t id, const uint8_t* pl, size_t len);
  bool motion(Session& s, uint8_t id, const uint8_t* pl, size_t len);
  void value(Session& s, uint8_t id, const uint8_t* pl, size_t len);
  size_t value_payload(uint8_t id, uint8_t* out) const;
  void step(Session& s, double dt);
  void finish(Session& s, uint16_t status);
  void reply(Session& s, uint8_t id, uint16_t status, const uint8_t* extra = nullptr, size_t n = 0);
  bool flush(Session& s);
  Wsg50SimConfig cfg_;
  mutable std::mutex m_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  int listen_fd_ = -1, port_ = 0;
  // the device (guarded by m_)
  enum class Mode { kIdle, kMove, kGrasp, kRelease, kHome } mode_ = Mode::kIdle;
  uint8_t pending_id_ = 0;  // the motion command whose result is due
  double width_ = 0, speed_ = 0, target_ = 0, cmd_speed_ = 50, force_limit_ = 20, accel_ = 1000;
  double soft_min_ = 0, soft_max_ = 0;
  bool soft_limits_ = false, homed_ = false, fast_stop_ = false, blocked_ = false;
  int grasp_state_ = 0;
  uint32_t grasps_ = 0, no_part_ = 0, lost_ = 0;
  Wsg50Fault fault_ = Wsg50Fault::kNone;
  int fault_n_ = 1, sent_ = 0;
  uint64_t connections_ = 0, commands_ = 0, crc_in_ = 0, faults_ = 0;
};

}  // namespace mca::gripper
