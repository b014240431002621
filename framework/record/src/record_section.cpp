// The `record:` config section: {file, select, compression, required, max_pending_mib,
// chunk_interval, chunk_mib}, or `record: FILE`. Paths relative to the file that says them;
// checked here, opened by the recorder. After the build, every select pattern must match a
// channel of the part.
#include <sys/stat.h>

#include <functional>

#include "mca/channel.h"
#include "mca/config_files.h"
#include "mca/config_section.h"
#include "mca/group.h"
#include "mca/module.h"
#include "mca/parameter.h"
#include "mca/record_config.h"

namespace mca {
namespace {

void parse_select(RecordConfig& c, const ConfigNode& s) {
  for (const ConfigNode& i : s.items()) {
    std::string p = i.scalar("a record.select pattern");
    if (p.empty() || p[0] != '/')
      throw ConfigError(i.where(), "record.select pattern '" + p +
                                       "' must start with '/', like '/hand/*' (topics are /group/module/so)");
    c.where_of["select." + std::to_string(c.select.size())] = i.where();
    c.select.push_back(p);
  }
}

void parse_record(Part& part, const ConfigNode& r) {
  RecordConfig& c = record_config(part);
  if (!c.file.empty()) throw ConfigError(r.where(), "'record' is given twice (first at " + c.where.str() + "); give it once");
  c.where = r.where();
  if (r.is_scalar()) {
    c.file = r.path("record");
    return;
  }
  r.expect_map("'record'");
  r.check_keys({"file", "select", "compression", "required", "max_pending_mib", "chunk_interval", "chunk_mib"}, "'record'");
  for (const auto& e : r.entries()) c.where_of[e.key] = e.value.where();
  if (!r["file"]) throw ConfigError(c.where, "'record' needs a 'file', e.g. 'record: {file: run.mcap}'");
  if (r["file"].scalar("record.file").empty()) throw ConfigError(r["file"].where(), "record.file must not be empty");
  c.file = r["file"].path("record.file");
  if (ConfigNode s = r["select"]) parse_select(c, s);
  if (ConfigNode v = r["compression"]) {
    c.compression = v.scalar("record.compression");
    if (c.compression != "none" && c.compression != "zstd" && c.compression != "lz4")
      throw ConfigError(v.where(), unknown_message("compression", c.compression, " for 'record'", "none, zstd, lz4"));
  }
  if (ConfigNode v = r["required"]) c.required = v.boolean("record.required");
  if (ConfigNode v = r["max_pending_mib"]) c.max_pending_mib = v.number("record.max_pending_mib", 1, 65536);
  if (ConfigNode v = r["chunk_mib"]) c.chunk_mib = v.number("record.chunk_mib", 0.001, 256);
  if (ConfigNode v = r["chunk_interval"])
    c.chunk_interval = v.duration("record.chunk_interval", std::chrono::milliseconds(1), std::chrono::hours(1), "1 ms .. 1 h");
}

void check_record(Part& part) {
  const RecordConfig& c = record_config(static_cast<const Part&>(part));
  if (c.file.empty()) return;
  check_record_select(describe_channels(part), c);
  check_record_target(part, c.file, record_file_where(c));
}

ConfigSection record_section() {
  return {"record", "mcakit::record", ConfigSection::Stage::kBeforeGroups, &parse_record, &check_record};
}

}  // namespace

const RecordConfig& record_config(const Part& part) {
  static const RecordConfig none;
  return part.extension_or(none);
}

void check_record_select(const std::vector<Channel>& all, const RecordConfig& config) {
  for (size_t i = 0; i < config.select.size(); ++i) {
    bool any = false;
    for (const auto& c : all) any = any || topic_matches(config.select[i], c.topic);
    if (any) continue;
    std::string topics;
    for (const auto& c : all) topics += (topics.empty() ? "" : ", ") + c.topic;
    auto w = config.where_of.find("select." + std::to_string(i));
    throw ConfigError(w != config.where_of.end() ? w->second : config.where,
                      "record select pattern '" + config.select[i] + "' matches no channel; channels: " + topics);
  }
}

SourceLocation record_file_where(const RecordConfig& config) {
  auto w = config.where_of.find("file");
  return w != config.where_of.end() ? w->second : config.where;
}

std::vector<std::pair<mcap::FileId, std::string>> part_input_files(const Part& part) {
  std::vector<std::pair<mcap::FileId, std::string>> out;
  if (const ConfigFiles* cf = part.find_extension<ConfigFiles>())
    for (const std::string& f : cf->files)
      if (auto id = mcap::file_id(f)) out.push_back({*id, "the part's config file '" + f + "'"});
  std::function<void(const Module&)> visit = [&](const Module& m) {
    for (const ParameterBase* p : m.parameters()) {
      const auto* sp = dynamic_cast<const Parameter<std::string>*>(p);
      if (!sp || !p->info().file_ || (*sp)().empty()) continue;
      const std::string f = p->resolve_path((*sp)());
      if (auto id = mcap::file_id(f)) out.push_back({*id, "the input file '" + f + "' of " + m.path() + "." + p->name()});
    }
    if (m.is_group())
      for (const auto& c : static_cast<const Group&>(m).children()) visit(*c);
  };
  visit(part.root());
  return out;
}

void check_record_target(const Part& part, const std::string& file, const SourceLocation& where) {
  struct stat st;
  if (::stat(file.c_str(), &st) != 0) return;  // created later; the recorder says why it cannot be
  if (!S_ISREG(st.st_mode) && !S_ISCHR(st.st_mode))
    throw ConfigError(where, "record file '" + file + "' is " +
                                 (S_ISDIR(st.st_mode)    ? "a directory"
                                  : S_ISFIFO(st.st_mode) ? "a FIFO"
                                  : S_ISSOCK(st.st_mode) ? "a socket"
                                                         : "not a regular file") +
                                 "; a recording goes to a regular file (or /dev/null)");
  if (!S_ISREG(st.st_mode)) return;
  const mcap::FileId id{uint64_t(st.st_dev), uint64_t(st.st_ino)};
  for (const auto& in : part_input_files(part))
    if (in.first == id)
      throw ConfigError(where, "record file '" + file + "' is " + in.second +
                                   ": recording into it would overwrite it; record into another file");
}

MCA_REGISTER_CONFIG_SECTION(record_section())

}  // namespace mca
