// What a part serves live (`live:` in a config, `--live [PORT]` on the command line), validated
// at load by the `live:` config section of mcakit::live and kept in the part's extension slot;
// the server itself is mca/live_server.h.
#pragma once
#include <map>
#include <string>

#include "mca/error.h"
#include "mca/part.h"

namespace mca {

struct LiveConfig : PartExtension {
  bool enabled = false;              // a `live:` block (or --live) asks for the server
  int port = 8765;                   // 0 = any free port (the server says which)
  std::string bind = "127.0.0.1";    // the address to listen on; loopback unless told otherwise
  bool allow_writes = false;         // clients may set parameters and publish to si/ci
  double rate_hz = 30;               // at most this many messages per second per channel
  double queue_mib = 8;              // per-client send queue; beyond it messages are dropped
  int max_clients = 16;
  SourceLocation where;              // the `live:` key (or the command line)
  std::map<std::string, SourceLocation> where_of;  // per key
};

// The part's live settings (made disabled on first use).
inline LiveConfig& live_config(Part& part) { return part.extension<LiveConfig>(); }
// The same, read-only; a default (disabled) when the part has none.
const LiveConfig& live_config(const Part& part);

}  // namespace mca
