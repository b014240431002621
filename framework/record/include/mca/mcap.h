// MCAP files (https://mcap.dev/spec): a writer and a reader of our own, small and strict.
// The writer puts messages into chunks (uncompressed, zstd or LZ4 frame), a MessageIndex per
// channel after each chunk, Schema and Channel records before the chunks that use them, and at
// the end DataEnd, a summary (Schema, Channel, Statistics, ChunkIndex, MetadataIndex), the
// SummaryOffset group and the Footer: what indexed readers (Foxglove, @mcap/core) need.
// The reader checks every length against the file and every CRC it meets, and throws
// mcap::Error with a message naming the file, the offset and what is wrong: never a crash,
// never a hang, never an allocation larger than kMaxRecordBytes. It opens only regular files
// (a FIFO is refused before anything can block), reads in large blocks, and takes a run of
// zero-length unknown records (the zeros of a hole) as damage.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mca/status.h"

namespace mca::mcap {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// CRC-32 as zlib computes it (reflected polynomial 0xEDB88320); pass the previous value to continue.
uint32_t crc32(const void* data, size_t n, uint32_t crc = 0);

enum class Compression { kNone, kZstd, kLz4 };
const char* to_string(Compression c);  // "", "zstd", "lz4" (the names in the file)
// "none" (or ""), "zstd", "lz4"; nullopt otherwise.
std::optional<Compression> parse_compression(std::string_view s);

// The most the reader takes in one piece: a record's content, a chunk's uncompressed records,
// the whole summary section. Records it does not need (attachments, indexes) are skipped.
constexpr uint64_t kMaxRecordBytes = uint64_t(1) << 30;

// A file by device and inode: "the same file" whatever path names it (./x, a symlink, a hard link).
struct FileId {
  uint64_t dev = 0, ino = 0;
  bool operator==(const FileId& o) const { return dev == o.dev && ino == o.ino; }
};
// The id of the file `path` names (following symlinks); nullopt when there is none.
std::optional<FileId> file_id(const std::string& path);

constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A, kStatistics = 0x0B,
  kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

using StringMap = std::map<std::string, std::string>;

namespace detail {
// An open file descriptor, closed when its owner goes, also when the owner's constructor throws.
struct Fd {
  int fd = -1;
  Fd() = default;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd();
  int close();  // 0, or -1 with errno
};
}  // namespace detail

struct Schema {
  uint16_t id = 0;
  std::string name, encoding, data;
};

struct Channel {
  uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  StringMap metadata;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::string_view data;  // valid during the callback only
};

struct ChunkIndex {
  uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t start_time = 0, end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct Metadata {
  std::string name;
  StringMap values;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  size_t chunk_bytes = size_t(4) << 20;  // a chunk is closed once its records reach this size
  int zstd_level = 1;
  std::string profile;                   // Header.profile ("" = none)
  std::string library = "mcakit";
  // Files the writer must never write over (its input, a part's config files): the target is
  // refused when it is one of them, before anything is truncated.
  std::vector<std::pair<FileId, std::string>> never_over;  // id, what it is ("the input")
};

class Writer {
 public:
  // Creates (truncates) `path` and writes magic and Header. Throws Error. Only a regular file
  // or a character device (/dev/null) is written: a FIFO, socket or directory is refused
  // before it is opened, and the open never blocks.
  Writer(const std::string& path, WriterOptions options = {});
  ~Writer();  // closes the file; an unfinished file is left as it is (mca mcap recover reads it)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Schema and Channel records go straight into the data section. Ids are 1, 2, ...
  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const StringMap& metadata = {});
  // Appends a message to the open chunk; closes the chunk once it is full. Throws Error when
  // the file cannot be written (disk full, file gone): the writer is unusable then.
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time, const void* data,
             size_t n);
  // A Metadata record (closes the open chunk first).
  void add_metadata(const std::string& name, const StringMap& values);
  // Writes the open chunk and its message indexes to the file (nothing when empty).
  void flush_chunk();
  bool chunk_open() const { return chunk_messages_ > 0; }
  uint64_t chunk_start_time() const { return chunk_start_; }
  // DataEnd, summary, summary offsets, Footer, magic; closes the file. Throws Error.
  void finish();
  bool finished() const { return finished_; }

  uint64_t bytes_written() const { return offset_; }
  const Statistics& statistics() const { return stats_; }

 private:
  void emit(const std::string& bytes);  // to the file, CRC and offset updated
  void emit3(std::string_view a, std::string_view b, std::string_view c);

  std::string path_;
  WriterOptions opt_;
  detail::Fd fd_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  bool finished_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<Metadata> metadata_;
  std::vector<std::pair<uint64_t, uint64_t>> metadata_pos_;  // offset, length
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics stats_;
  bool any_message_ = false;
  // the open chunk
  std::string chunk_;
  uint64_t chunk_messages_ = 0, chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (time, offset)
  std::string compressed_;
};

// Reading. `path` is only for messages.
class Reader {
 public:
  // Opens the file and reads magic, Footer and summary (when there is one). Throws Error;
  // also when the Footer is missing unless `allow_incomplete` (then complete() is false and
  // read_messages() scans the data section up to the first torn record). Without
  // `use_summary` the Footer and summary are not read at all (recover rebuilds them).
  explicit Reader(const std::string& path, bool allow_incomplete = false, bool use_summary = true);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  uint64_t file_size() const { return size_; }
  FileId id() const { return id_; }
  bool has_summary() const { return has_summary_; }
  bool complete() const { return complete_; }
  std::string profile, library;  // from the Header
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<ChunkIndex> chunks;  // from the summary, in file order
  std::optional<Statistics> statistics;
  std::vector<std::pair<std::string, std::pair<uint64_t, uint64_t>>> metadata_index;  // name -> (offset, length)

  // Every message of the file (through the chunk index when there is a summary, else by a
  // linear scan), chunk by chunk in file order; `fn` returns false to stop. Checks chunk
  // CRCs and that every message's channel exists. Throws Error.
  void read_messages(const std::function<bool(const Message&)>& fn);
  // The Metadata records named in the summary (or met in a linear scan).
  std::vector<Metadata> metadata();
  // The data section record by record from the start, for files without a summary.
  // Ok when it reached DataEnd or the Footer, else an error that says where and why it
  // stopped (a truncated record: what a killed writer leaves, a record over kMaxRecordBytes, a
  // run of zero-length unknown records); complete chunks before it are delivered either way.
  // Only Schema, Channel, Message, Chunk and Metadata records are read: others come with
  // empty content.
  Status scan(const std::function<void(uint8_t op, std::string_view content, uint64_t offset)>& fn);
  // Decompresses (and checks) the chunk record whose content is `content`; `records` gets
  // its records. Throws Error.
  void chunk_records(std::string_view content, uint64_t offset, std::string& records);
  // A Schema / Channel met at `offset`: kept, or Error when its id is already taken by
  // another definition (both offsets named); the same definition again is fine.
  void define_schema(Schema s, uint64_t offset);
  void define_channel(Channel c, uint64_t offset);

 private:
  std::string read_at(uint64_t offset, uint64_t n, const char* what);
  // A view of [offset, offset + n) through a 1 MiB block buffer (valid until the next call).
  std::string_view view_at(uint64_t offset, uint64_t n, const char* what);
  void read_footer(uint64_t hlen);
  void summary_record(uint8_t op, std::string_view content, uint64_t at);
  [[noreturn]] void fail(uint64_t offset, const std::string& what) const;
  void read_summary(uint64_t start, uint64_t summary_offset_start, uint32_t crc);
  void messages_of(std::string_view records, uint64_t chunk_offset, const std::function<bool(const Message&)>& fn,
                   bool& go_on);

  std::string path_;
  detail::Fd fd_;
  uint64_t size_ = 0;
  bool has_summary_ = false;
  bool complete_ = true;
  uint64_t data_end_ = 0;  // where the summary starts (or the footer)
  FileId id_;
  std::string block_;            // the block buffer of view_at
  uint64_t block_at_ = 0;        // the file offset of block_[0]
  std::string big_;              // a piece larger than the block
  std::map<uint16_t, uint64_t> schema_at_, channel_at_;  // where each id was defined
};

// Parses a Schema / Channel / Message record content (shared by reader and recover). Throws Error.
Schema parse_schema(std::string_view content);
Channel parse_channel(std::string_view content);
Message parse_message(std::string_view content);
Metadata parse_metadata(std::string_view content);

struct RecoverReport {
  uint64_t chunks = 0, messages = 0, schemas = 0, channels = 0;
  std::string stopped;  // "" when the input was complete, else where its data ended and why
};
// Rebuilds a complete, indexed file from `in` (e.g. after the writer was killed): every
// message of every complete chunk, the schemas, channels and metadata; a torn last record is
// left out. It reads only the data section (never the summary it rebuilds). Throws Error when
// `in` is not an MCAP file at all, `out` cannot be written, or `out` is `in` (by device and
// inode, whatever the paths: the input is never written over).
RecoverReport recover(const std::string& in, const std::string& out, Compression compression);

}  // namespace mca::mcap
