// The MCAP writer: records are built in memory and reach the file a chunk at a time.
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <sys/uio.h>
#include <unistd.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>

#include "mca/mcap.h"
#include "mcap_internal.h"

namespace mca::mcap {

// Slicing by 8: eight tables, eight bytes a step (a few GB/s instead of a few hundred MB/s).
uint32_t crc32(const void* data, size_t n, uint32_t crc) {
  static const auto t = [] {
    std::array<std::array<uint32_t, 256>, 8> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
      for (int s = 1; s < 8; ++s) t[size_t(s)][i] = (t[size_t(s) - 1][i] >> 8) ^ t[0][t[size_t(s) - 1][i] & 0xFF];
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  while (n >= 8) {
    const uint32_t lo = crc ^ (uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24);
    crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^ t[3][p[4]] ^ t[2][p[5]] ^
          t[1][p[6]] ^ t[0][p[7]];
    p += 8;
    n -= 8;
  }
  while (n--) crc = t[0][(crc ^ *p++) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

const char* to_string(Compression c) {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    default: return "";
  }
}

std::optional<Compression> parse_compression(std::string_view s) {
  if (s.empty() || s == "none") return Compression::kNone;
  if (s == "zstd") return Compression::kZstd;
  if (s == "lz4") return Compression::kLz4;
  return std::nullopt;
}

namespace detail {

void put_record(std::string& out, uint8_t op, const std::string& content) {
  out += char(op);
  put_u64(out, content.size());
  out += content;
}

void compress(Compression c, int level, const std::string& in, std::string& out) {
  if (c == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
    if (ZSTD_isError(n)) throw Error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (c == Compression::kLz4) {
    LZ4F_preferences_t prefs;
    std::memset(&prefs, 0, sizeof prefs);
    prefs.frameInfo.contentSize = in.size();
    out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
    size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
    if (LZ4F_isError(n)) throw Error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    out.clear();  // (uncompressed chunks are written from `in` itself)
  }
}

std::string file_kind(unsigned mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

namespace {
// A target the writer may write: a regular file that is none of `never`, or a character
// device (/dev/null, /dev/full). Throws Error saying what it is otherwise.
void check_target(const std::string& path, const struct stat& st, const WriterOptions& o) {
  if (!S_ISREG(st.st_mode) && !S_ISCHR(st.st_mode))
    throw Error("cannot write '" + path + "': it is " + file_kind(st.st_mode) + ", not a regular file");
  const FileId id{uint64_t(st.st_dev), uint64_t(st.st_ino)};
  for (const auto& n : o.never_over)
    if (S_ISREG(st.st_mode) && n.first == id)
      throw Error("refusing to write '" + path + "': it is " + n.second + " (the same file by device and inode)");
}
}  // namespace

}  // namespace detail

using namespace detail;

// Checked before the open (a FIFO would block it), opened without blocking and without
// truncating, checked again on the descriptor, and only then truncated.
Writer::Writer(const std::string& path, WriterOptions options) : path_(path), opt_(std::move(options)) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) check_target(path, st, opt_);
  fd_.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | O_NONBLOCK | O_NOCTTY, 0644);
  if (fd_.fd < 0) throw Error("cannot create '" + path + "': " + std::strerror(errno));
  if (::fstat(fd_.fd, &st) != 0) throw Error("cannot stat '" + path + "': " + std::strerror(errno));
  check_target(path, st, opt_);
  struct statfs fs;  // /proc and /sys hold kernel settings, not files to record into
  if (::fstatfs(fd_.fd, &fs) == 0 && (fs.f_type == 0x9fa0 || fs.f_type == 0x62656572))
    throw Error("cannot write '" + path + "': it is in /proc or /sys (a kernel interface, not a file)");
  if (S_ISREG(st.st_mode) && ::ftruncate(fd_.fd, 0) != 0)
    throw Error("cannot truncate '" + path + "': " + std::strerror(errno));
  const int flags = ::fcntl(fd_.fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd_.fd, F_SETFL, flags & ~O_NONBLOCK);
  std::string out(reinterpret_cast<const char*>(kMagic), 8);
  std::string h;
  put_str(h, opt_.profile);
  put_str(h, opt_.library);
  put_record(out, kHeader, h);
  emit(out);
}

Writer::~Writer() = default;

detail::Fd::~Fd() { close(); }

int detail::Fd::close() {
  if (fd < 0) return 0;
  const int rc = ::close(fd);
  fd = -1;
  return rc;
}

void Writer::emit(const std::string& bytes) { emit3(bytes, {}, {}); }

// Up to three pieces in one writev(2) call: a chunk's header, its records, its indexes.
void Writer::emit3(std::string_view a, std::string_view b, std::string_view c) {
  if (fd_.fd < 0) throw Error("'" + path_ + "' is closed");
  const std::string_view parts[3] = {a, b, c};
  const size_t total = a.size() + b.size() + c.size();
  size_t done = 0;
  while (done < total) {  // (a short write continues where it stopped)
    iovec iov[3];
    int n = 0;
    size_t before = 0;
    for (const auto& p : parts) {
      if (done < before + p.size()) {
        const size_t off = done > before ? done - before : 0;
        iov[n++] = {const_cast<char*>(p.data() + off), p.size() - off};
      }
      before += p.size();
    }
    ssize_t w = ::writev(fd_.fd, iov, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw Error("cannot write '" + path_ + "': " + std::strerror(errno));
    }
    done += size_t(w);
  }
  for (const auto& p : parts) data_crc_ = crc32(p.data(), p.size(), data_crc_);
  offset_ += total;
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  Schema s{uint16_t(schemas_.size() + 1), name, encoding, data};
  std::string out;
  put_record(out, kSchema, record_content(s, kSchemaFields));
  emit(out);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& enc, const StringMap& md) {
  Channel ch{uint16_t(channels_.size() + 1), schema_id, topic, enc, md};
  std::string out;
  put_record(out, kChannel, record_content(ch, kChannelFields));
  emit(out);
  channels_.push_back(std::move(ch));
  stats_.channel_message_counts[channels_.back().id] = 0;
  return channels_.back().id;
}

void Writer::write(uint16_t channel, uint32_t seq, uint64_t log_time, uint64_t publish_time, const void* data, size_t n) {
  if (channel == 0 || channel > channels_.size()) throw Error("message for unknown channel " + std::to_string(channel));
  if (chunk_messages_ == 0) {
    chunk_start_ = chunk_end_ = log_time;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel].emplace_back(log_time, chunk_.size());
  unsigned char h[1 + 8 + 2 + 4 + 8 + 8];  // the record header and fields, then one append
  auto le = [&h](size_t at, uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) h[at + size_t(i)] = (unsigned char)(v >> (8 * i));
  };
  h[0] = kMessage;
  le(1, 2 + 4 + 8 + 8 + n, 8);
  le(9, channel, 2);
  le(11, seq, 4);
  le(15, log_time, 8);
  le(23, publish_time, 8);
  chunk_.append(reinterpret_cast<const char*>(h), sizeof h);
  chunk_.append(static_cast<const char*>(data), n);
  ++chunk_messages_;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel];
  if (!any_message_ || log_time < stats_.start_time) stats_.start_time = log_time;
  if (!any_message_ || log_time > stats_.end_time) stats_.end_time = log_time;
  any_message_ = true;
  if (chunk_.size() >= opt_.chunk_bytes) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_messages_ == 0) return;
  compress(opt_.compression, opt_.zstd_level, chunk_, compressed_);
  const std::string& body = opt_.compression == Compression::kNone ? chunk_ : compressed_;
  ChunkIndex ci;
  ci.start_time = chunk_start_;
  ci.end_time = chunk_end_;
  ci.offset = offset_;
  ci.compression = to_string(opt_.compression);
  ci.compressed_size = body.size();
  ci.uncompressed_size = chunk_.size();
  std::string c, head, out;
  put_u64(c, chunk_start_);
  put_u64(c, chunk_end_);
  put_u64(c, chunk_.size());
  put_u32(c, crc32(chunk_.data(), chunk_.size()));
  put_str(c, ci.compression);
  put_u64(c, body.size());
  head += char(kChunk);
  put_u64(head, c.size() + body.size());
  head += c;
  ci.length = head.size() + body.size();
  uint64_t at = offset_ + ci.length;
  for (const auto& kv : chunk_index_) {
    std::string m;
    put_u16(m, kv.first);
    put_u32(m, uint32_t(kv.second.size() * 16));
    for (const auto& e : kv.second) {
      put_u64(m, e.first);
      put_u64(m, e.second);
    }
    ci.message_index_offsets[kv.first] = at;
    size_t before = out.size();
    put_record(out, kMessageIndex, m);
    at += out.size() - before;
  }
  ci.message_index_length = out.size();
  emit3(head, body, out);  // one writev(2): the chunk and its indexes reach the file together
  struct stat st;
  if (::fstat(fd_.fd, &st) == 0 && st.st_nlink == 0)  // writes to a deleted file succeed: say so
    throw Error("'" + path_ + "' was deleted while recording");
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  chunk_messages_ = 0;
}

void Writer::add_metadata(const std::string& name, const StringMap& values) {
  flush_chunk();
  Metadata md{name, values};
  std::string out;
  put_record(out, kMetadata, record_content(md, kMetadataFields));
  metadata_pos_.emplace_back(offset_, out.size());
  metadata_.push_back(std::move(md));
  emit(out);
  ++stats_.metadata_count;
}

void Writer::finish() {
  if (finished_) return;
  flush_chunk();
  {
    std::string c, out;
    put_u32(c, data_crc_);
    put_record(out, kDataEnd, c);
    emit(out);
  }
  const uint64_t summary_start = offset_;
  std::string s;
  struct Group {
    uint8_t op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](uint8_t op, const std::function<void()>& body) {
    uint64_t start = summary_start + s.size();
    body();
    uint64_t len = summary_start + s.size() - start;
    if (len) groups.push_back({op, start, len});
  };
  group(kSchema, [&] {
    for (const auto& sc : schemas_) put_record(s, kSchema, record_content(sc, kSchemaFields));
  });
  group(kChannel, [&] {
    for (const auto& ch : channels_) put_record(s, kChannel, record_content(ch, kChannelFields));
  });
  stats_.schema_count = uint16_t(schemas_.size());
  stats_.channel_count = uint32_t(channels_.size());
  group(kStatistics, [&] { put_record(s, kStatistics, record_content(stats_, kStatisticsFields)); });
  group(kChunkIndex, [&] {
    for (const auto& ci : chunk_indexes_) put_record(s, kChunkIndex, record_content(ci, kChunkIndexFields));
  });
  group(kMetadataIndex, [&] {
    for (size_t i = 0; i < metadata_.size(); ++i) {
      std::string c;
      put_u64(c, metadata_pos_[i].first);
      put_u64(c, metadata_pos_[i].second);
      put_str(c, metadata_[i].name);
      put_record(s, kMetadataIndex, c);
    }
  });
  const uint64_t summary_offset_start = summary_start + s.size();
  for (const auto& g : groups) {
    std::string c;
    c += char(g.op);
    put_u64(c, g.start);
    put_u64(c, g.length);
    put_record(s, kSummaryOffset, c);
  }
  // Footer: summary_crc covers the summary, the summary offsets and the footer up to the CRC.
  s += char(kFooter);
  put_u64(s, 8 + 8 + 4);
  put_u64(s, summary_start);
  put_u64(s, summary_offset_start);
  put_u32(s, crc32(s.data(), s.size()));
  s.append(reinterpret_cast<const char*>(kMagic), 8);
  emit(s);
  if (::fsync(fd_.fd) != 0 && errno != EINVAL && errno != EROFS)
    throw Error("cannot write '" + path_ + "': " + std::strerror(errno));
  if (fd_.close() != 0) throw Error("cannot write '" + path_ + "': " + std::strerror(errno));
  finished_ = true;
}

}  // namespace mca::mcap
