// The MCAP reader: every length is checked against what is left before it is used, so that a
// damaged file gives an Error, never a crash, a hang or a huge allocation.
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>

#include "mca/mcap.h"
#include "mcap_internal.h"

namespace mca::mcap {

using detail::Cursor;

namespace {
constexpr uint64_t kFooterRecord = 1 + 8 + 20;
constexpr uint64_t kBlock = uint64_t(1) << 20;  // the block buffer of sequential reads

std::string hex_op(uint8_t op) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02X", op);
  return b;
}
}  // namespace

Reader::Reader(const std::string& path, bool allow_incomplete, bool use_summary) : path_(path) {
  // A FIFO (or a device) can block in open(): what is not a regular file is refused before it
  // is opened, and the open itself does not block; fstat checks the file that was opened.
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw Error(path + ": not a regular file (" + detail::file_kind(st.st_mode) + ")");
  fd_.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd_.fd < 0) throw Error(path + ": cannot open: " + std::strerror(errno));
  if (::fstat(fd_.fd, &st) != 0) throw Error(path + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw Error(path + ": not a regular file (" + detail::file_kind(st.st_mode) + ")");
  id_ = FileId{uint64_t(st.st_dev), uint64_t(st.st_ino)};
  size_ = uint64_t(st.st_size);
  if (size_ == 0) throw Error(path + ": empty file (0 bytes), not an MCAP file");
  if (size_ < 8 || read_at(0, 8, "magic") != std::string_view(reinterpret_cast<const char*>(kMagic), 8))
    throw Error(path + ": not an MCAP file (it does not start with the MCAP magic 89 4D 43 41 50 30 0D 0A)");
  // Header
  if (size_ < 8 + 9) fail(8, "truncated: no Header record");
  std::string hdr = read_at(8, 9, "Header");
  Cursor hc(hdr, "Header");
  if (hc.u8() != kHeader) fail(8, "the first record is not a Header");
  uint64_t hlen = hc.u64();
  if (hlen > size_ - 17) fail(8, "Header length " + std::to_string(hlen) + " runs past the end of the file");
  std::string h = read_at(17, hlen, "Header");
  try {
    Cursor(h, "Header record").read(profile, library);
  } catch (const Error& e) {
    fail(17, e.what());
  }
  data_end_ = size_;
  if (!use_summary) {
    complete_ = false;
    return;
  }
  if (size_ < 17 + hlen + kFooterRecord + 8 ||
      read_at(size_ - 8, 8, "magic") != std::string_view(reinterpret_cast<const char*>(kMagic), 8)) {
    if (allow_incomplete) {
      complete_ = false;
      return;
    }
    fail(size_, "incomplete: no Footer and closing magic (was the writer killed? `mca mcap recover IN OUT` rebuilds the index)");
  }
  read_footer(hlen);
}

Reader::~Reader() = default;

void Reader::read_footer(uint64_t hlen) {
  const uint64_t fpos = size_ - 8 - kFooterRecord;
  std::string f = read_at(fpos, kFooterRecord, "Footer");
  Cursor fc(f, "Footer");
  if (fc.u8() != kFooter || fc.u64() != 20) fail(fpos, "no Footer record before the closing magic");
  const uint64_t summary_start = fc.u64(), summary_offset_start = fc.u64();
  const uint32_t crc = fc.u32();
  data_end_ = fpos;
  if (summary_start == 0) return;
  if (summary_start < 17 + hlen || summary_start > fpos)
    fail(fpos, "Footer: summary_start " + std::to_string(summary_start) + " lies outside the file's records");
  if (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > fpos))
    fail(fpos, "Footer: summary_offset_start " + std::to_string(summary_offset_start) + " lies outside the summary");
  read_summary(summary_start, summary_offset_start ? summary_offset_start : fpos, crc);
  data_end_ = summary_start;
}

void Reader::fail(uint64_t offset, const std::string& what) const {
  throw Error(path_ + ": at offset " + std::to_string(offset) + ": " + what);
}

std::string Reader::read_at(uint64_t offset, uint64_t n, const char* what) {
  if (offset > size_ || n > size_ - offset)
    fail(offset, std::string(what) + " of " + std::to_string(n) + " bytes runs past the end of the file (" +
                     std::to_string(size_) + " bytes)");
  if (n > kMaxRecordBytes + 9)
    fail(offset, std::string(what) + " of " + std::to_string(n) + " bytes is larger than the 1 GiB this reader takes");
  std::string out(size_t(n), '\0');
  size_t done = 0;
  while (done < n) {
    ssize_t r = ::pread(fd_.fd, out.data() + done, size_t(n) - done, off_t(offset + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) fail(offset, std::string("cannot read ") + what + ": " + (r < 0 ? std::strerror(errno) : "file shrank"));
    done += size_t(r);
  }
  return out;
}

std::string_view Reader::view_at(uint64_t offset, uint64_t n, const char* what) {
  if (n > kBlock) {
    big_ = read_at(offset, n, what);
    return big_;
  }
  if (offset < block_at_ || offset - block_at_ + n > block_.size()) {
    if (offset > size_ || n > size_ - offset) read_at(offset, n, what);  // fails with the message
    block_ = read_at(offset, std::min<uint64_t>(kBlock, size_ - offset), what);
    block_at_ = offset;
  }
  return std::string_view(block_).substr(size_t(offset - block_at_), size_t(n));
}

void Reader::read_summary(uint64_t start, uint64_t end, uint32_t crc) {
  const uint64_t crc_end = size_ - 8 - kFooterRecord + 1 + 8 + 16;  // up to the Footer's CRC field
  if (crc_end - start > kMaxRecordBytes)
    fail(start, "the summary of " + std::to_string(crc_end - start) + " bytes is larger than the 1 GiB this reader takes");
  if (crc != 0) {
    uint32_t c = 0;
    for (uint64_t at = start; at < crc_end; at += kBlock) {
      std::string_view v = view_at(at, std::min<uint64_t>(kBlock, crc_end - at), "summary");
      c = crc32(v.data(), v.size(), c);
    }
    if (c != crc) fail(start, "summary CRC mismatch (the summary or the footer is damaged; `mca mcap recover` rebuilds it)");
  }
  has_summary_ = true;
  int empty_run = 0;
  for (uint64_t pos = start; pos < end;) {
    if (end - pos < 9) fail(pos, "truncated record in the summary");
    Cursor rc(view_at(pos, 9, "record"), "record");
    const uint8_t op = rc.u8();
    const uint64_t len = rc.u64();
    if (len > end - pos - 9) fail(pos, "record " + hex_op(op) + " of " + std::to_string(len) + " bytes runs past the summary");
    empty_run = !detail::known_op(op) && len == 0 ? empty_run + 1 : 0;
    if (empty_run >= detail::kMaxEmptyRun)
      fail(pos, std::to_string(empty_run) + " zero-length records of unknown opcodes in a row: zeros, not a summary");
    if (op == kSchema || op == kChannel || op == kChunkIndex || op == kStatistics || op == kMetadataIndex)
      summary_record(op, view_at(pos + 9, len, "summary record"), pos);
    pos += 9 + len;
  }
  for (const auto& kv : channels)
    if (kv.second.schema_id != 0 && !schemas.count(kv.second.schema_id))
      fail(start, "channel " + std::to_string(kv.first) + " (" + kv.second.topic + ") names schema " +
                      std::to_string(kv.second.schema_id) + ", which the summary does not have");
}

void Reader::chunk_records(std::string_view content, uint64_t offset, std::string& out) {
  std::string_view records;
  uint64_t usize = 0;
  uint32_t crc = 0;
  std::string comp;
  try {
    Cursor c(content, "Chunk record");
    uint64_t start_time = 0, end_time = 0;  // the chunk index has them
    c.read(start_time, end_time, usize, crc, comp);
    records = c.bytes(c.u64());
  } catch (const Error& e) {
    fail(offset, e.what());
  }
  if (usize > kMaxRecordBytes)
    fail(offset, "chunk claims " + std::to_string(usize) + " uncompressed bytes (more than the 1 GiB this reader takes)");
  out.clear();
  if (comp.empty()) {
    if (records.size() != usize)
      fail(offset, "uncompressed chunk holds " + std::to_string(records.size()) + " bytes, its header says " +
                       std::to_string(usize));
    out.assign(records);
  } else if (comp == "zstd") {
    unsigned long long fs = ZSTD_getFrameContentSize(records.data(), records.size());
    if (fs == ZSTD_CONTENTSIZE_ERROR) fail(offset, "zstd chunk: not a zstd frame");
    if (fs != ZSTD_CONTENTSIZE_UNKNOWN && fs != usize)
      fail(offset, "zstd chunk: frame holds " + std::to_string(fs) + " bytes, the chunk says " + std::to_string(usize));
    out.resize(size_t(usize));
    size_t n = ZSTD_decompress(out.data(), out.size(), records.data(), records.size());
    if (ZSTD_isError(n)) fail(offset, std::string("zstd chunk: ") + ZSTD_getErrorName(n));
    if (n != usize) fail(offset, "zstd chunk: " + std::to_string(n) + " bytes decompressed, the chunk says " + std::to_string(usize));
  } else if (comp == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) fail(offset, "lz4: no decompression context");
    std::unique_ptr<LZ4F_dctx, size_t (*)(LZ4F_dctx*)> guard(ctx, &LZ4F_freeDecompressionContext);
    // Before allocating: the frame's own content size (when it has one) must agree, and LZ4
    // cannot expand more than about 255 times.
    LZ4F_frameInfo_t info;
    size_t in_at = records.size();
    size_t r0 = LZ4F_getFrameInfo(ctx, &info, records.data(), &in_at);
    if (LZ4F_isError(r0)) fail(offset, std::string("lz4 chunk: ") + LZ4F_getErrorName(r0));
    if (info.contentSize != 0 && info.contentSize != usize)
      fail(offset, "lz4 chunk: frame holds " + std::to_string(info.contentSize) + " bytes, the chunk says " + std::to_string(usize));
    if (usize > uint64_t(records.size()) * 256 + 4096)
      fail(offset, "lz4 chunk: " + std::to_string(records.size()) + " compressed bytes cannot hold " + std::to_string(usize));
    out.resize(size_t(usize));
    size_t out_at = 0;
    for (;;) {
      size_t in_n = records.size() - in_at, out_n = out.size() - out_at;
      size_t r = LZ4F_decompress(ctx, out.data() + out_at, &out_n, records.data() + in_at, &in_n, nullptr);
      if (LZ4F_isError(r)) fail(offset, std::string("lz4 chunk: ") + LZ4F_getErrorName(r));
      in_at += in_n;
      out_at += out_n;
      if (r == 0) break;  // frame complete
      if (in_n == 0 && out_n == 0)
        fail(offset, "lz4 chunk: the frame needs more than the " + std::to_string(usize) + " bytes the chunk says, or is cut short");
    }
    if (out_at != usize)
      fail(offset, "lz4 chunk: " + std::to_string(out_at) + " bytes decompressed, the chunk says " + std::to_string(usize));
  } else {
    fail(offset, "chunk uses unknown compression '" + comp + "' (known: none, zstd, lz4)");
  }
  if (crc != 0 && crc32(out.data(), out.size()) != crc) fail(offset, "chunk CRC mismatch (the chunk's data is damaged)");
}

void Reader::messages_of(std::string_view records, uint64_t chunk_offset, const std::function<bool(const Message&)>& fn,
                         bool& go_on) {
  size_t pos = 0;
  while (pos < records.size() && go_on) {
    if (records.size() - pos < 9) fail(chunk_offset, "chunk ends inside a record header");
    Cursor rc(records.substr(pos, 9), "record");
    uint8_t op = rc.u8();
    uint64_t len = rc.u64();
    if (len > records.size() - pos - 9)
      fail(chunk_offset, "record " + hex_op(op) + " in the chunk claims " + std::to_string(len) + " bytes, more than the chunk holds");
    std::string_view content = records.substr(pos + 9, size_t(len));
    pos += 9 + size_t(len);
    try {
      if (op == kMessage) {
        Message m = parse_message(content);
        if (!channels.count(m.channel_id))
          fail(chunk_offset, "message for channel " + std::to_string(m.channel_id) + ", which the file does not define");
        go_on = fn(m);
      } else if (op == kSchema) {
        define_schema(parse_schema(content), chunk_offset);
      } else if (op == kChannel) {
        define_channel(parse_channel(content), chunk_offset);
      }
    } catch (const Error& e) {
      if (std::string_view(e.what()).substr(0, path_.size()) == path_) throw;
      fail(chunk_offset, e.what());
    }
  }
}

void Reader::read_messages(const std::function<bool(const Message&)>& fn) {
  bool go_on = true;
  std::string records;
  if (has_summary_) {
    for (const ChunkIndex& ci : chunks) {
      if (!go_on) return;
      if (ci.offset < 8 || ci.offset > data_end_ || ci.length > data_end_ - ci.offset || ci.length < 9)
        fail(ci.offset, "the chunk index points outside the data section");
      std::string rec = read_at(ci.offset, ci.length, "chunk");
      Cursor rc(std::string_view(rec).substr(0, 9), "record");
      if (rc.u8() != kChunk || rc.u64() != ci.length - 9) fail(ci.offset, "the chunk index does not point at a chunk record");
      chunk_records(std::string_view(rec).substr(9), ci.offset, records);
      messages_of(records, ci.offset, fn, go_on);
    }
    return;
  }
  Status stop = scan([&](uint8_t op, std::string_view content, uint64_t offset) {
    if (!go_on) return;
    if (op == kChunk) {
      chunk_records(content, offset, records);
      messages_of(records, offset, fn, go_on);
    } else if (op == kMessage) {
      Message m = parse_message(content);
      if (!channels.count(m.channel_id))
        fail(offset, "message for channel " + std::to_string(m.channel_id) + ", which the file does not define");
      go_on = fn(m);
    } else if (op == kSchema) {
      define_schema(parse_schema(content), offset);
    } else if (op == kChannel) {
      define_channel(parse_channel(content), offset);
    }
  });
  if (!stop && go_on) fail(size_, stop.message());
}

std::vector<Metadata> Reader::metadata() {
  std::vector<Metadata> out;
  for (const auto& mi : metadata_index) {
    const auto [off, len] = mi.second;
    if (len < 9) fail(off, "MetadataIndex names a record shorter than a record header");
    std::string rec = read_at(off, len, "metadata");
    Cursor rc(std::string_view(rec).substr(0, 9), "record");
    if (rc.u8() != kMetadata || rc.u64() != len - 9) fail(off, "the metadata index does not point at a Metadata record");
    try {
      out.push_back(parse_metadata(std::string_view(rec).substr(9)));
    } catch (const Error& e) {
      fail(off, e.what());
    }
  }
  return out;
}

Status Reader::scan(const std::function<void(uint8_t, std::string_view, uint64_t)>& fn) {
  std::string hdr = read_at(8, 9, "Header");
  Cursor hc(hdr, "Header");
  hc.u8();
  uint64_t pos = 17 + hc.u64();
  int empty_run = 0;
  for (;;) {
    const std::string at = " at offset " + std::to_string(pos);
    if (pos == size_) return Status::error("the data ends" + at + " without DataEnd or Footer");
    if (size_ - pos < 9) return Status::error("a record header" + at + " is cut short");
    Cursor c(view_at(pos, 9, "record"), "record");
    const uint8_t op = c.u8();
    const uint64_t len = c.u64();
    if (len > size_ - pos - 9)
      return Status::error("record " + hex_op(op) + at + " claims " + std::to_string(len) + " bytes, only " +
                           std::to_string(size_ - pos - 9) + " are left (cut short)");
    if (op == kDataEnd || op == kFooter) return {};
    empty_run = !detail::known_op(op) && len == 0 ? empty_run + 1 : 0;
    if (empty_run >= detail::kMaxEmptyRun)
      return Status::error(std::to_string(empty_run) + " zero-length records of unknown opcodes in a row up to offset " +
                           std::to_string(pos) + ": zeros (a hole or overwritten data), not records");
    const bool wanted = op == kSchema || op == kChannel || op == kMessage || op == kChunk || op == kMetadata;
    if (wanted && len > kMaxRecordBytes)
      return Status::error("record " + hex_op(op) + at + " claims " + std::to_string(len) +
                           " bytes, more than the 1 GiB this reader takes in one record");
    try {
      fn(op, wanted ? view_at(pos + 9, len, "record") : std::string_view(), pos);
    } catch (const Error& e) {
      if (std::string_view(e.what()).substr(0, path_.size()) == path_) throw;
      fail(pos, e.what());
    }
    pos += 9 + len;
  }
}

}  // namespace mca::mcap
