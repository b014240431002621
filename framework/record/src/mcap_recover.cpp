// `recover`: copies the sound part of a damaged or unfinished MCAP file into a new, complete
// one. A chunk counts only when all of it is sound; the first damaged record ends the copy.
// Only the data section is read: a damaged summary or footer is what recover replaces.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mca/mcap.h"
#include "mcap_internal.h"

namespace mca::mcap {
namespace {

// Copies records into the writer, renumbering schemas and channels as the writer gives them.
class Copier {
 public:
  Copier(Writer& w, RecoverReport& rep) : w_(w), rep_(rep) {}

  void copy(uint8_t op, std::string_view content, uint64_t offset) {
    if (op == kSchema) {
      Schema s = parse_schema(content);
      if (!schema_ids_.count(s.id)) {
        schema_ids_[s.id] = w_.add_schema(s.name, s.encoding, s.data);
        ++rep_.schemas;
      }
    } else if (op == kChannel) {
      copy_channel(parse_channel(content), offset);
    } else if (op == kMessage) {
      Message m = parse_message(content);
      auto it = channel_ids_.find(m.channel_id);
      if (it == channel_ids_.end())
        throw Error("at offset " + std::to_string(offset) + ": message for undefined channel " + std::to_string(m.channel_id));
      w_.write(it->second, m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size());
      ++rep_.messages;
    } else if (op == kMetadata) {
      Metadata md = parse_metadata(content);
      w_.add_metadata(md.name, md.values);
    }
  }

 private:
  void copy_channel(const Channel& ch, uint64_t offset) {
    auto seen = channels_.find(ch.id);
    if (seen != channels_.end()) {
      const Channel& old = seen->second.first;
      if (old.topic == ch.topic && old.schema_id == ch.schema_id && old.message_encoding == ch.message_encoding &&
          old.metadata == ch.metadata)
        return;  // the same definition again
      throw Error("at offset " + std::to_string(offset) + ": channel id " + std::to_string(ch.id) +
                  " is defined twice: topic '" + old.topic + "' at offset " + std::to_string(seen->second.second) +
                  " and topic '" + ch.topic + "' here");
    }
    uint16_t sid = 0;
    if (ch.schema_id != 0) {
      auto it = schema_ids_.find(ch.schema_id);
      if (it == schema_ids_.end())
        throw Error("at offset " + std::to_string(offset) + ": channel " + ch.topic + " names an unknown schema");
      sid = it->second;
    }
    channel_ids_[ch.id] = w_.add_channel(sid, ch.topic, ch.message_encoding, ch.metadata);
    channels_.emplace(ch.id, std::make_pair(ch, offset));
    ++rep_.channels;
  }

  Writer& w_;
  RecoverReport& rep_;
  std::map<uint16_t, uint16_t> schema_ids_, channel_ids_;
  std::map<uint16_t, std::pair<Channel, uint64_t>> channels_;  // as first defined, and where
};

// The records of a chunk's (uncompressed) records, every one checked to lie inside it.
std::vector<std::pair<uint8_t, std::string_view>> split_records(std::string_view rs, uint64_t offset) {
  std::vector<std::pair<uint8_t, std::string_view>> inner;
  size_t pos = 0;
  while (pos < rs.size()) {
    if (rs.size() - pos < 9) throw Error("at offset " + std::to_string(offset) + ": chunk ends inside a record header");
    detail::Cursor c(rs.substr(pos, 9), "record");
    uint8_t iop = c.u8();
    uint64_t len = c.u64();
    if (len > rs.size() - pos - 9) throw Error("at offset " + std::to_string(offset) + ": a record overruns its chunk");
    inner.emplace_back(iop, rs.substr(pos + 9, size_t(len)));
    pos += 9 + size_t(len);
  }
  return inner;
}

}  // namespace

RecoverReport recover(const std::string& in, const std::string& out, Compression compression) {
  Reader r(in, true, false);  // the data section only: the summary is what is rebuilt
  WriterOptions wo;
  wo.compression = compression;
  wo.profile = r.profile;
  wo.never_over.push_back({r.id(), "the input '" + in + "'"});
  Writer w(out, wo);
  RecoverReport rep;
  Copier copier(w, rep);
  bool bad = false;
  std::string records;
  Status scanned = r.scan([&](uint8_t op, std::string_view content, uint64_t offset) {
    if (bad) return;
    try {
      if (op != kChunk) {
        copier.copy(op, content, offset);
        return;
      }
      // a chunk counts only when all of it is sound: check it whole before writing any of it
      r.chunk_records(content, offset, records);
      for (const auto& rec : split_records(records, offset)) copier.copy(rec.first, rec.second, offset);
      ++rep.chunks;
    } catch (const Error& e) {
      bad = true;
      rep.stopped = e.what();
    }
  });
  if (rep.stopped.empty()) rep.stopped = scanned.message();
  w.add_metadata("mcakit.recovered", {{"from", in}, {"stopped", rep.stopped.empty() ? "complete" : rep.stopped}});
  w.finish();
  return rep;
}

}  // namespace mca::mcap
