// What a part records (`record:` in a config, `--record` on the command line), validated at
// load; the recorder itself is the mcakit::record library (mca/recorder.h).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "mca/error.h"
#include "mca/time.h"

namespace mca {

struct RecordConfig {
  std::string file;                  // the MCAP file; "" = no recording
  std::vector<std::string> select;   // topic globs ("/hand/*"); empty = every channel
  std::string compression = "zstd";  // none, zstd, lz4
  bool required = false;             // a recording that fails stops the part (else it goes on)
  double max_pending_mib = 64;       // memory of data waiting for the disk; beyond it, drops
  Duration chunk_interval = std::chrono::seconds(1);  // a chunk reaches the file at least this often
  double chunk_mib = 4;              // ... or once it holds this much
  SourceLocation where;              // the `record:` key (or the command line)
  std::map<std::string, SourceLocation> where_of;  // per key ("select" of the list, each "select.N")
};

}  // namespace mca
