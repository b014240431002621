// What a part records (`record:` in a config, `--record` on the command line), validated at
// load by the `record:` config section of mcakit::record and kept in the part's extension
// slot; the recorder itself is mca/recorder.h.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "mca/channel.h"
#include "mca/error.h"
#include "mca/part.h"
#include "mca/time.h"

namespace mca {

struct RecordConfig : PartExtension {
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

// The part's recording settings (made empty, file "", on first use).
inline RecordConfig& record_config(Part& part) { return part.extension<RecordConfig>(); }
// The same, read-only; a default (nothing recorded) when the part has none.
const RecordConfig& record_config(const Part& part);
// Throws ConfigError at the pattern's location (where_of "select.N") when a pattern of
// `select` matches no channel of `all`, listing the topics.
void check_record_select(const std::vector<Channel>& all, const RecordConfig& config);

}  // namespace mca
