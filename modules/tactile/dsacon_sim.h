// A DSACON32 controller simulator that speaks the protocol of dsacon_protocol.h over TCP
// (127.0.0.1) or a pseudo-terminal, for the driver's tests and the dsacon32_sim tool. It
// streams frames of four 4 x 7 matrices (two per finger) showing a contact patch (the model of
// tactile/patch.h), and can inject faults: bad CRCs, truncated packets, garbage bytes, wrong
// lengths, silence, disconnects.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tactile/patch.h"

namespace mca::tactile {

enum class Fault { kNone, kCrc, kTruncate, kGarbage, kLength, kSilence, kDisconnect };
const char* to_string(Fault f);
bool parse_fault(const std::string& s, Fault& f);

struct SimulatorConfig {
  bool use_pty = false;
  int port = 0;             // TCP port; 0 picks a free one
  double force_n = 3.0;     // the contact shown on both pads
  double cu_mm = 0, cv_mm = 0;
  bool own_finger1 = false;        // finger 1 shows its own contact (cu1_mm, cv1_mm), else the same
  double cu1_mm = 0, cv1_mm = 0;
  PatchModel model;
  Fault fault = Fault::kNone;
  int fault_every = 10;     // frames between faults
  int silence_ms = 1500;
  bool stream_on_connect = false;  // push frames before being asked (the host must skip them)
  int stream_rate = 100;           // frames/s for stream_on_connect
};

class Dsacon32Simulator {
 public:
  static constexpr int kMatrices = 4, kCellsX = 4, kCellsY = 7, kCells = kMatrices * kCellsX * kCellsY;
  explicit Dsacon32Simulator(SimulatorConfig c);
  ~Dsacon32Simulator();
  void start();  // throws std::runtime_error
  void stop();
  // "tcp:127.0.0.1:PORT" or the pty's slave path
  std::string address() const;
  void set_contact(double force_n, double cu_mm, double cv_mm);
  // A contact of its own on each finger's pad (finger f at cu[f], cv[f]), the same force.
  void set_contacts(double force_n, const double cu_mm[2], const double cv_mm[2]);
  void set_fault(Fault f, int every);
  uint64_t frames_sent() const { return frames_.load(); }
  uint64_t connections() const { return connections_.load(); }
  uint64_t faults_injected() const { return faults_.load(); }
  // The 112 cells of a frame in the pad layout (finger 0: 7 x 8, then finger 1) and in the
  // controller's matrix order.
  void cells(uint16_t* matrix_order) const;

 private:
  struct Session;  // the state of one connection (dsacon_sim.cpp)
  // What reading from the host left the connection in: go on (stream a frame if due), try
  // again (a pty without a reader on the other side), or closed.
  enum class Step { kContinue, kRetry, kClosed };
  void run();
  void serve(int fd);
  Step receive(Session& s);
  void answer(Session& s, uint8_t id, const uint8_t* pl, size_t len, std::vector<uint8_t>& body);
  void acquisition(Session& s, const uint8_t* pl, size_t len);
  bool stream_frame(Session& s);
  bool inject_fault(Session& s, std::chrono::steady_clock::time_point now);
  SimulatorConfig cfg_;
  mutable std::mutex m_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> frames_{0}, connections_{0}, faults_{0};
  int listen_fd_ = -1, pty_master_ = -1, port_ = 0;
  std::string pty_name_;
};

}  // namespace mca::tactile
