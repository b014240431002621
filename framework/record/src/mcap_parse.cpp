// Record contents of the MCAP reader: Schema, Channel, Message, Metadata and the summary's
// index records, each field checked to lie inside its record; and the rule that an id is
// defined once (the same definition may come again: data section and summary both have it).
#include <sys/stat.h>

#include "mca/mcap.h"
#include "mcap_internal.h"

namespace mca::mcap {

using detail::Cursor;

std::optional<FileId> file_id(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{uint64_t(st.st_dev), uint64_t(st.st_ino)};
}

Schema parse_schema(std::string_view content) {
  Cursor c(content, "Schema record");
  Schema s;
  s.id = c.u16();
  s.name = c.str();
  s.encoding = c.str();
  s.data = std::string(c.bytes(c.u32()));
  if (s.id == 0) throw Error("Schema record: id 0 is reserved");
  return s;
}

Channel parse_channel(std::string_view content) {
  Cursor c(content, "Channel record");
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.str();
  ch.message_encoding = c.str();
  ch.metadata = c.map();
  return ch;
}

Message parse_message(std::string_view content) {
  Cursor c(content, "Message record");
  Message m;
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  m.data = c.rest();
  return m;
}

Metadata parse_metadata(std::string_view content) {
  Cursor c(content, "Metadata record");
  Metadata m;
  m.name = c.str();
  m.values = c.map();
  return m;
}

void Reader::define_schema(Schema s, uint64_t offset) {
  auto it = schemas.find(s.id);
  if (it != schemas.end()) {
    const Schema& old = it->second;
    if (old.name == s.name && old.encoding == s.encoding && old.data == s.data) return;
    fail(offset, "schema id " + std::to_string(s.id) + " is defined twice: '" + old.name + "' at offset " +
                     std::to_string(schema_at_[s.id]) + " and '" + s.name + "' here");
  }
  schema_at_[s.id] = offset;
  schemas[s.id] = std::move(s);
}

void Reader::define_channel(Channel c, uint64_t offset) {
  auto it = channels.find(c.id);
  if (it != channels.end()) {
    const Channel& old = it->second;
    if (old.topic == c.topic && old.schema_id == c.schema_id && old.message_encoding == c.message_encoding &&
        old.metadata == c.metadata)
      return;
    fail(offset, "channel id " + std::to_string(c.id) + " is defined twice: topic '" + old.topic + "' at offset " +
                     std::to_string(channel_at_[c.id]) + " and topic '" + c.topic + "' here");
  }
  channel_at_[c.id] = offset;
  channels[c.id] = std::move(c);
}

namespace {
ChunkIndex parse_chunk_index(std::string_view content) {
  Cursor c(content, "ChunkIndex record");
  ChunkIndex ci;
  ci.start_time = c.u64();
  ci.end_time = c.u64();
  ci.offset = c.u64();
  ci.length = c.u64();
  Cursor m(c.bytes(c.u32()), "ChunkIndex record");
  while (m.left()) {
    uint16_t ch = m.u16();
    ci.message_index_offsets[ch] = m.u64();
  }
  ci.message_index_length = c.u64();
  ci.compression = c.str();
  ci.compressed_size = c.u64();
  ci.uncompressed_size = c.u64();
  return ci;
}

Statistics parse_statistics(std::string_view content) {
  Cursor c(content, "Statistics record");
  Statistics st;
  st.message_count = c.u64();
  st.schema_count = c.u16();
  st.channel_count = c.u32();
  st.attachment_count = c.u32();
  st.metadata_count = c.u32();
  st.chunk_count = c.u32();
  st.start_time = c.u64();
  st.end_time = c.u64();
  Cursor m(c.bytes(c.u32()), "Statistics record");
  while (m.left()) {
    uint16_t ch = m.u16();
    st.channel_message_counts[ch] = m.u64();
  }
  return st;
}
}  // namespace

void Reader::summary_record(uint8_t op, std::string_view content, uint64_t at) {
  try {
    if (op == kSchema) {
      define_schema(parse_schema(content), at);
    } else if (op == kChannel) {
      define_channel(parse_channel(content), at);
    } else if (op == kChunkIndex) {
      chunks.push_back(parse_chunk_index(content));
    } else if (op == kStatistics) {
      statistics = parse_statistics(content);
    } else if (op == kMetadataIndex) {
      Cursor c(content, "MetadataIndex record");
      uint64_t off = c.u64(), len = c.u64();
      metadata_index.push_back({c.str(), {off, len}});
    }
  } catch (const Error& e) {
    if (std::string_view(e.what()).substr(0, path_.size()) == path_) throw;
    fail(at, e.what());
  }
}

}  // namespace mca::mcap
