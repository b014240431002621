// Record contents of the MCAP reader: Schema, Channel, Message, Metadata and the summary's
// index records, each field checked to lie inside its record; and the rule that an id is
// defined once (the same definition may come again: data section and summary both have it).
#include <sys/stat.h>

#include "mca/mcap.h"
#include "mcap_internal.h"

namespace mca::mcap {

using detail::Cursor;
using detail::parse_record;

std::optional<FileId> file_id(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{uint64_t(st.st_dev), uint64_t(st.st_ino)};
}

Schema parse_schema(std::string_view content) {
  Schema s = parse_record<Schema>(content, "Schema record", detail::kSchemaFields);
  if (s.id == 0) throw Error("Schema record: id 0 is reserved");
  return s;
}

Channel parse_channel(std::string_view content) {
  return parse_record<Channel>(content, "Channel record", detail::kChannelFields);
}

Message parse_message(std::string_view content) {
  return parse_record<Message>(content, "Message record", detail::kMessageFields);
}

Metadata parse_metadata(std::string_view content) {
  return parse_record<Metadata>(content, "Metadata record", detail::kMetadataFields);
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
  return parse_record<ChunkIndex>(content, "ChunkIndex record", detail::kChunkIndexFields);
}

Statistics parse_statistics(std::string_view content) {
  return parse_record<Statistics>(content, "Statistics record", detail::kStatisticsFields);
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
