// The live server's limits and timings, in one place: what a client may ask for, how much of
// its input is echoed back in a status, how long the server waits for it, how often the
// server's own messages go out, what the live: section accepts, and the client's own. The
// frame size limit (live::kMaxFrameBytes) is in mca/live_protocol.h, since clients need it too.
#pragma once
#include <chrono>
#include <cstddef>

#include "mca/json_limits.h"
#include "mca/live_protocol.h"

namespace mca::live {

// ---- client input ----
// (JSON nested deeper than mca::kMaxJsonDepth, mca/json_limits.h, is refused before parsing)
inline constexpr size_t kMaxSubscriptions = 1024;     // per client
inline constexpr size_t kMaxClientChannels = 1024;    // advertised by one client
inline constexpr size_t kMaxSetParameters = 256;      // in one setParameters (a loop's command queue holds 1024)
inline constexpr size_t kMaxHandshaking = 32;         // connections before their handshake; the oldest goes
// A status quotes at most this much of what the client sent.
inline constexpr size_t kEchoName = 128;              // a parameter name or a topic
inline constexpr size_t kEchoKey = 64;                // an op or an element name
inline constexpr size_t kEchoValue = 32;              // a JSON value (an id)

// ---- what the live: section accepts (live_section.cpp) ----
inline constexpr int kMaxClientsLimit = 16;     // live.max_clients: 1 .. this
inline constexpr double kMinRateHz = 0.1;       // live.rate_hz: this .. kMaxRateHz
inline constexpr double kMaxRateHz = 1000;
inline constexpr double kMaxQueueMib = 1024;    // live.queue_mib: kMinSendQueueBytes .. this

// ---- timeouts ----
inline constexpr std::chrono::seconds kHttpReadTimeout{10};    // the upgrade request
inline constexpr std::chrono::seconds kHandshakeTimeout{10};   // the WebSocket handshake
inline constexpr std::chrono::seconds kIdleTimeout{30};        // pinged after half of it; then closed
inline constexpr std::chrono::seconds kRejectWriteTimeout{5};  // an HTTP refusal's answer

// ---- server timings ----
inline constexpr std::chrono::milliseconds kPumpPeriod{50};     // the timer: the wake-up's safety net
inline constexpr std::chrono::milliseconds kTimePeriod{50};     // binary time messages
inline constexpr std::chrono::seconds kDropReportPeriod{1};    // "N messages dropped" statuses
inline constexpr std::chrono::seconds kStatsPeriod{1};         // the /mcakit/stats channel
inline constexpr int kServerNice = 10;                          // the server thread, below the loops
// One drain of the taps encodes for at most this long; beyond it, the messages still waiting
// are passed over (as if not due), so that a producer faster than the encoder (images on a
// busy machine) cannot keep the server's thread in one drain for ever.
inline constexpr std::chrono::milliseconds kDrainBudget{200};

// ---- memory ----
inline constexpr double kBytesPerMib = double(size_t(1) << 20);  // live.queue_mib is in MiB
inline constexpr size_t kTapRingBytes = size_t(8) << 20;     // the rings of all channel taps together
inline constexpr size_t kMinSendQueueBytes = size_t(64) << 10;  // per client, whatever live.queue_mib says
inline constexpr size_t kStatsSlots = 4;                      // snapshots a stats tap holds

// ---- the client (mca/live_client.h) ----
inline constexpr size_t kClientMaxMessageBytes = size_t(256) << 20;
inline constexpr size_t kClientMaxKept = 100000;  // messages kept while waiting for an answer
inline constexpr std::chrono::seconds kClientSendTimeout{10};
inline constexpr std::chrono::seconds kClientHandshakeTimeout{5};
// Past a deadline, how long the client waits for the operation's own timeout to report.
inline constexpr std::chrono::milliseconds kClientDeadlineSlack{100};
inline constexpr size_t kClientEcho = 64;  // an error quotes at most this much of a text

}  // namespace mca::live
