// mca mcap info|echo|recover: looking into recordings (mca/mcap.h).
#include <charconv>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "mca/json_limits.h"
#include "mca/mcap.h"
#include "mca/status.h"

namespace mca::tool {

namespace {

using ojson = nlohmann::ordered_json;

const char* kMcapUsage =
    "Usage: mca mcap COMMAND ...\n"
    "  info FILE                 channels, schemas, message counts, time range, chunks, compression, drops\n"
    "  echo FILE TOPIC [--csv]   the messages of one topic: one JSON line each (time_s seq json), or CSV\n"
    "                            with a column per element of a vector channel\n"
    "  recover IN OUT [--compression zstd|lz4|none]\n"
    "                            rebuild a complete, indexed file from one whose writer was killed\n"
    "Exit codes: 0 success, 1 the file is damaged or cannot be read, 2 usage error (also OUT naming IN).\n";

std::string seconds(uint64_t ns) {
  char b[40];
  std::snprintf(b, sizeof b, "%llu.%09llu", (unsigned long long)(ns / 1000000000ULL), (unsigned long long)(ns % 1000000000ULL));
  return b;
}

int info(const std::string& path) {
  mcap::Reader r(path);
  std::map<uint16_t, uint64_t> counts;
  uint64_t total = 0, first = ~uint64_t(0), last = 0;
  r.read_messages([&](const mcap::Message& m) {  // reads (and checks) every chunk
    ++counts[m.channel_id];
    ++total;
    first = std::min(first, m.log_time);
    last = std::max(last, m.log_time);
    return true;
  });
  if (r.statistics && r.statistics->message_count != total)
    throw mcap::Error(path + ": the statistics say " + std::to_string(r.statistics->message_count) +
                      " messages, the chunks hold " + std::to_string(total));
  std::map<std::string, uint64_t> comp;
  for (const auto& c : r.chunks) ++comp[c.compression.empty() ? "none" : c.compression];
  std::cout << "file:        " << path << " (" << r.file_size() << " bytes)\n";
  std::cout << "library:     " << (r.library.empty() ? "-" : r.library) << (r.profile.empty() ? "" : ", profile " + r.profile)
            << "\n";
  std::cout << "messages:    " << total << "\n";
  if (total) {
    std::cout << "time:        " << seconds(first) << " .. " << seconds(last) << " s (" << std::fixed << std::setprecision(3)
              << double(last - first) / 1e9 << " s)" << std::defaultfloat << "\n";
  }
  std::cout << "chunks:      " << r.chunks.size();
  for (const auto& kv : comp) std::cout << (kv.first == comp.begin()->first ? " (" : ", ") << kv.first << " " << kv.second;
  std::cout << (comp.empty() ? "" : ")") << "\n";
  std::map<std::string, std::string> drops;
  for (const auto& md : r.metadata())
    if (md.name == "mcakit.drops") drops.insert(md.values.begin(), md.values.end());
  std::cout << "schemas:     " << r.schemas.size() << "\n";
  std::cout << "channels:    " << r.channels.size() << "\n";
  size_t w = 5;
  for (const auto& kv : r.channels) w = std::max(w, kv.second.topic.size());
  std::cout << "  " << std::left << std::setw(4) << "id" << std::setw(int(w) + 2) << "topic" << std::setw(10) << "messages"
            << std::setw(9) << "dropped" << "schema\n";
  for (const auto& kv : r.channels) {
    const auto& ch = kv.second;
    auto s = r.schemas.find(ch.schema_id);
    auto d = drops.find(ch.topic);
    std::cout << "  " << std::setw(4) << ch.id << std::setw(int(w) + 2) << ch.topic << std::setw(10) << counts[ch.id]
              << std::setw(9) << (d == drops.end() ? "0" : d->second)
              << (s == r.schemas.end() ? "-" : s->second.name + " (" + ch.message_encoding + ", " + s->second.encoding + ")")
              << "\n";
  }
  std::cout << std::right;
  auto t = drops.find("total");
  std::cout << "dropped:     " << (t == drops.end() ? "not recorded" : t->second) << "\n";
  for (const auto& md : r.metadata()) {
    if (md.name == "mcakit.drops") continue;
    std::cout << "metadata:    " << md.name << ":";
    for (const auto& kv : md.values) std::cout << " " << kv.first << "=" << kv.second;
    std::cout << "\n";
  }
  return 0;
}

// A CSV field as RFC 4180 has it: quoted (quotes doubled) when it holds a comma, a quote or a
// line break, so that a text value never splits or shifts the columns.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A vector element: the number; null as nan, booleans as 0/1; anything else (the data of
// another writer) as its JSON text in one CSV field. Its depth is bounded by the parse.
void print_number(std::ostream& out, const ojson& v) {
  if (v.is_number()) {
    char b[32];
    auto res = std::to_chars(b, b + sizeof b, v.get<double>());
    out.write(b, res.ptr - b);
  } else if (v.is_null()) {
    out << "nan";
  } else if (v.is_boolean()) {
    out << (v.get<bool>() ? 1 : 0);
  } else if (v.is_string()) {
    out << csv_field(v.get<std::string>());
  } else {
    out << csv_field(v.dump(-1, ' ', false, ojson::error_handler_t::replace));
  }
}

// The JSON of a message or schema, nesting bounded (mca/json_limits.h); an error when it is
// not JSON or too deep.
Result<ojson> parse_bounded(std::string_view text) {
  if (json_too_deep(text))
    return Result<ojson>(Status::error("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels"));
  ojson v = ojson::parse(text.begin(), text.end(), nullptr, false);
  if (v.is_discarded()) return Result<ojson>(Status::error("not JSON"));
  return Result<ojson>(std::move(v));
}

int echo(const std::string& path, const std::string& topic, bool csv) {
  mcap::Reader r(path);
  if (!r.has_summary())  // the channels are in the data section only: a first pass finds them
    (void)r.scan([&](uint8_t op, std::string_view content, uint64_t offset) {  // a torn end: those before it
      if (op == mcap::kSchema) r.define_schema(mcap::parse_schema(content), offset);
      if (op == mcap::kChannel) r.define_channel(mcap::parse_channel(content), offset);
    });
  const mcap::Channel* ch = nullptr;
  std::string topics;
  for (const auto& kv : r.channels) {
    if (kv.second.topic == topic) ch = &kv.second;
    topics += (topics.empty() ? "" : ", ") + kv.second.topic;
  }
  if (!ch) {
    std::cerr << "mca mcap echo: " << path << " has no topic '" << topic << "'; topics: " << topics << "\n";
    return 1;
  }
  std::vector<std::string> columns;
  if (csv) {
    auto s = r.schemas.find(ch->schema_id);
    Result<ojson> schema = s == r.schemas.end() ? Result<ojson>(Status::error("no schema")) : parse_bounded(s->second.data);
    if (ch->message_encoding != "json" || !schema || !schema->is_object() || !schema->contains("properties") ||
        !(*schema)["properties"].is_object() || (s != r.schemas.end() && s->second.name.rfind("mca.", 0) != 0)) {
      std::cerr << "mca mcap echo: --csv needs a vector channel (JSON with element properties); " << topic << " is "
                << (s == r.schemas.end() ? "schemaless" : s->second.name) << "\n";
      return 1;
    }
    std::cout << "time_s,seq";
    for (const auto& kv : (*schema)["properties"].items()) {
      columns.push_back(kv.key());
      std::cout << "," << csv_field(kv.key());
    }
    std::cout << "\n";
  }
  const uint16_t id = ch->id;
  r.read_messages([&](const mcap::Message& m) {
    if (m.channel_id != id) return true;
    std::cout << seconds(m.log_time) << (csv ? "," : " ") << m.sequence << (csv ? "" : " ");
    if (!csv) {
      std::cout.write(m.data.data(), std::streamsize(m.data.size()));
      std::cout << "\n";
      return true;
    }
    Result<ojson> v = parse_bounded(m.data);
    if (!v || !v->is_object())
      throw mcap::Error(path + ": message " + std::to_string(m.sequence) + " of " + topic + " is not a JSON object" +
                        (v ? "" : " (" + v.message() + ")"));
    for (const auto& c : columns) {
      std::cout << ",";
      auto it = v->find(c);
      if (it == v->end()) std::cout << "nan";
      else print_number(std::cout, *it);
    }
    std::cout << "\n";
    return true;
  });
  return 0;
}

}  // namespace

int mcap_command(int argc, char** argv) {
  // argv[0] = "mcap"
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kMcapUsage;
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kMcapUsage;
    return 0;
  }
  const std::string cmd = args[0];
  std::vector<std::string> pos;
  bool csv = false, help = false;
  std::string compression = "zstd";
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") help = true;
    else if (a == "--csv" && cmd == "echo") csv = true;
    else if (a == "--compression" && cmd == "recover" && i + 1 < args.size()) compression = args[++i];
    else if (!a.empty() && a[0] == '-' && a != "-") {
      std::cerr << "mca mcap " << cmd << ": unknown option '" << a << "'\n" << kMcapUsage;
      return 2;
    } else pos.push_back(a);
  }
  if (help) {
    std::cout << kMcapUsage;
    return 0;
  }
  const size_t want = cmd == "info" ? 1 : 2;
  if (cmd != "info" && cmd != "echo" && cmd != "recover") {
    std::cerr << "mca mcap: unknown command '" << cmd << "'\n" << kMcapUsage;
    return 2;
  }
  if (pos.size() != want) {
    std::cerr << "mca mcap " << cmd << ": expected " << (cmd == "info" ? "FILE" : cmd == "echo" ? "FILE TOPIC" : "IN OUT")
              << "\n" << kMcapUsage;
    return 2;
  }
  try {
    if (cmd == "info") return info(pos[0]);
    if (cmd == "echo") return echo(pos[0], pos[1], csv);
    auto c = mcap::parse_compression(compression);
    if (!c) {
      std::cerr << "mca mcap recover: unknown compression '" << compression << "'; known: none, zstd, lz4\n";
      return 2;
    }
    const auto in_id = mcap::file_id(pos[0]), out_id = mcap::file_id(pos[1]);
    if (pos[0] == pos[1] || (in_id && out_id && *in_id == *out_id)) {  // ./x, a symlink, a hard link
      std::cerr << "mca mcap recover: IN and OUT must be different files ('" << pos[1] << "' is '" << pos[0] << "')\n";
      return 2;
    }
    mcap::RecoverReport rep = mcap::recover(pos[0], pos[1], *c);
    std::cout << "recovered " << rep.messages << " messages in " << rep.chunks << " chunks, " << rep.channels
              << " channels, " << rep.schemas << " schemas into " << pos[1] << "\n";
    std::cout << (rep.stopped.empty() ? std::string("the input was complete") : "the input ended: " + rep.stopped) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cout.flush();
    std::cerr << "mca mcap " << cmd << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace mca::tool
