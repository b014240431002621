// LiveServer: the Foxglove WebSocket protocol (foxglove.sdk.v1 / foxglove.websocket.v1) for a
// running part, so that Foxglove (or Lichtblick, or `mca live`) watches every data vector and
// image blackboard, reads and sets parameters and, with live.allow_writes, pokes inputs.
//
//   mca::LiveServer live(part, mca::live_config(part));  // built, not started: binds the port
//   part.start(); live.start();
//   ... part runs; clients come and go ...
//   live.stop(); part.stop();
//
// Channels are those of mca/channels.h (the recorder's): vectors as JSON with a JSON schema,
// images as foxglove.CompressedImage. The loops hand their values through the channel taps'
// lock-free rings only, and only in the cycles some client wants (subscribed and due under
// the rate); such a push wakes the server (mca/channels.h TapWake: an eventfd write when the
// server sleeps, nothing when it is awake). The server drains them on a thread of its own (nice 10), encodes only
// what some client subscribed to and what is due under the per-channel rate (live.rate_hz),
// and queues it per client up to live.queue_mib: a slow client loses messages (counted,
// reported to it by a status message and in the summary), it never slows a loop.
// Parameters: getParameters, setParameters (runtime ones, at the next cycle boundary, through
// Part::set_parameter; refused with a status error that says why), parameter subscriptions.
// Client publishing to /<module>/si and /ci (JSON {element: value}) only with allow_writes.
// Binds live.bind (127.0.0.1 by default); at most live.max_clients clients (<= 16); frames
// over 1 MiB close the connection; bad input gets a status error.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>

#include "mca/live_config.h"
#include "mca/part.h"

namespace mca {

class LiveServer {
 public:
  // Attaches the taps and binds the port (std::runtime_error when it cannot, e.g. in use).
  // `part` must be built and not yet started, and outlive the server.
  LiveServer(Part& part, const LiveConfig& config);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  // After part.start(): the server's thread accepts clients and serves them.
  void start();
  // Closes every connection and joins the thread. Idempotent.
  void stop();

  int port() const;         // the bound port (the chosen one for port 0)
  std::string url() const;  // "ws://127.0.0.1:8765"
  size_t clients() const;   // connected now
  uint64_t clients_served() const;
  uint64_t messages_sent() const;  // data messages queued to clients
  uint64_t dropped() const;        // data messages a client's full send queue could not take
  uint64_t tap_dropped() const;  // values the taps' rings could not take
  uint64_t wakeups() const;      // times a loop's tap woke the server (eventfd writes)
  // One line: "live: ws://...: N clients served, M messages sent, D dropped (send queues), T dropped (taps)".
  void print_summary(std::ostream& out) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mca
