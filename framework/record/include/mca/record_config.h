// What a part records (`record:` in a config, `--record` on the command line), validated at
// load by the `record:` config section of mcakit::record and kept in the part's extension
// slot; the recorder itself is mca/recorder.h.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "mca/channel.h"
#include "mca/error.h"
#include "mca/mcap.h"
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

// The files a part reads (its config files and includes, the files its modules' file
// parameters name: calibrations, scenes, images), by device and inode, each with what it is.
std::vector<std::pair<mcap::FileId, std::string>> part_input_files(const Part& part);
// Throws ConfigError at `where` when `file` exists and is not a regular file or character
// device (a FIFO would block the part's start, a directory cannot hold a recording), or is
// one of the part's input files (it would be overwritten). Opens nothing.
void check_record_target(const Part& part, const std::string& file, const SourceLocation& where);
// The location of the record file's setting (the `file:` key, or `record:` itself).
SourceLocation record_file_where(const RecordConfig& config);

}  // namespace mca
