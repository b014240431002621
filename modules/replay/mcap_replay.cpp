// replay.Mcap: a recording (mca run --record) played back as a mock sensor. One vector topic
// goes into this module's SO, element by element under the recorded names; image topics
// (/blackboards/NAME) go into the image boards bound to its ports image0..image3. Each message
// is played in the first cycle at or after its recorded time relative to the recording's
// start, counted from this part's first cycle: under the simulated clock a replay is
// deterministic, and a recorded image arrives in the cycle that recorded it.
//
// Everything is read, checked and decoded at configure(): sense() only copies into the SO
// and into preallocated board buffers, so it allocates nothing. The memory this takes is
// bounded by max_preload_mib (a longer recording is refused with a message saying so).
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <charconv>
#include <ostream>
#include <set>

#include "mca/channels.h"
#include "mca/json_limits.h"
#include "mca/mcap.h"
#include "mca/registry.h"
#include "vision/image_board.h"

namespace mca::replay {

namespace {
constexpr size_t kMaxElements = 10000;  // of one vector, as of an interface in a part config

// Finds the first key that an object of a JSON text has twice (a JSON schema whose
// properties repeat a name would otherwise keep only the last).
struct DuplicateKeys : nlohmann::json::json_sax_t {
  std::vector<std::set<std::string>> objects;  // the keys of each open object (arrays: empty)
  std::string duplicate;
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return open(); }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    if (objects.empty() || objects.back().insert(k).second) return true;
    duplicate = k;
    return false;  // stops the parse
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }
  bool open() {
    objects.emplace_back();
    return true;
  }
  bool close() {
    objects.pop_back();
    return true;
  }
};

std::string duplicate_key(const std::string& text) {
  DuplicateKeys d;
  nlohmann::json::sax_parse(text, &d, nlohmann::json::input_format_t::json, false);
  return d.duplicate;
}

// The recording's start time (Metadata "mcakit", start_time_ns), or -1 when it has none.
int64_t recorded_start(mcap::Reader& r, const std::string& path) {
  int64_t start = -1;
  for (const auto& md : r.metadata()) {
    auto it = md.values.find("start_time_ns");
    if (md.name != "mcakit" || it == md.values.end()) continue;
    const std::string& v = it->second;
    const auto res = std::from_chars(v.data(), v.data() + v.size(), start);
    if (res.ec != std::errc() || res.ptr != v.data() + v.size() || start < 0)
      throw ConfigError("replay: " + path + ": the metadata's start_time_ns '" + v.substr(0, 40) +
                        "' is not a time in nanoseconds (a whole number >= 0)");
  }
  return start;
}
}  // namespace

class McapReplay : public Module {
 public:
  Parameter<std::string> file{this, "file", "", ParamInfo().file().describe("the MCAP recording (mca run --record); required")};
  Parameter<std::string> topic{this, "topic", "",
                               ParamInfo().describe("vector topic played into so by element name, e.g. /vision/planner/so; "
                                                    "empty = no vector")};
  Parameter<double> max_preload_mib{this, "max_preload_mib", 1024,
                                    ParamInfo().range(1, 65536).unit("MiB").describe(
                                        "memory for the decoded messages; a longer recording is refused")};
  std::array<BlackboardWriter<cv::Mat>, 4> images{{
      {this, "image0", "image played from /blackboards/<the bound board's name>", false},
      {this, "image1", "a second image board", false},
      {this, "image2", "a third image board", false},
      {this, "image3", "a fourth image board", false},
  }};

  void configure() override {
    if (file().empty()) throw ConfigError("parameter 'file' is required (a recording made with mca run --record)");
    const std::string path = file.resolve_path(file());
    try {
      load(path);
    } catch (const mcap::Error& e) {
      throw ConfigError(std::string("replay: ") + e.what());
    }
  }

  void sense() override {
    if (!started_) {
      started_ = true;
      start_ = now();
    }
    const int64_t elapsed = (now() - start_).count();
    size_t v = next_vector_;
    while (v < vector_times_.size() && vector_times_[v] <= elapsed) ++v;
    if (v != next_vector_) {
      const double* vals = &vector_values_[(v - 1) * so().size()];
      for (size_t i = 0; i < so().size(); ++i) so().set(i, vals[i]);
      played_vectors_ += v - next_vector_;
      next_vector_ = v;
    }
    for (Track& t : tracks_) {
      size_t k = t.next;
      while (k < t.times.size() && t.times[k] <= elapsed) ++k;
      if (k == t.next) continue;
      t.frames[k - 1].copyTo(t.port->begin_write());  // same size and type: no allocation
      t.port->commit(start_ + Duration(t.times[k - 1]));
      played_images_ += k - t.next;
      t.next = k;
    }
  }

  void start() override {
    started_ = false;
    next_vector_ = 0;
    for (Track& t : tracks_) t.next = 0;
    played_vectors_ = played_images_ = 0;
  }

  void health(std::ostream& out) const override {
    out << "played " << played_vectors_ << " of " << vector_times_.size() << " vector messages, " << played_images_ << " of "
        << total_images_ << " images";
  }

 private:
  struct Track {
    BlackboardWriter<cv::Mat>* port;
    uint16_t channel = 0;
    std::vector<int64_t> times;  // ns after the recording's start
    std::vector<cv::Mat> frames;
    size_t next = 0;
  };

  // The JSON schema of channel `ch`, checked to describe a vector: JSON messages, an object
  // of at most kMaxElements number properties, each named once. Throws ConfigError saying why.
  nlohmann::ordered_json vector_schema(const mcap::Reader& r, const mcap::Channel& ch, const std::string& path) {
    const std::string what = "replay: topic '" + topic() + "' of " + path;
    auto s = r.schemas.find(ch.schema_id);
    auto kind = ch.metadata.find("kind");
    if (kind != ch.metadata.end() && kind->second != "vector")
      throw ConfigError(what + " is a " + kind->second + " channel (" + (s == r.schemas.end() ? "schemaless" : s->second.name) +
                        "), not a vector; play image topics through the ports image0..image3");
    if (ch.message_encoding != "json" || s == r.schemas.end())
      throw ConfigError(what + " is not a vector channel (JSON with element properties)");
    if (json_too_deep(s->second.data))
      throw ConfigError(what + ": its schema is nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    const std::string dup = duplicate_key(s->second.data);
    if (!dup.empty()) throw ConfigError(what + ": its schema names '" + dup + "' twice (each element must be named once)");
    auto schema = nlohmann::ordered_json::parse(s->second.data, nullptr, false);
    if (!schema.is_object() || !schema.contains("properties") || !schema["properties"].is_object())
      throw ConfigError(what + " is not a vector channel (JSON with element properties)");
    const auto& props = schema["properties"];
    if (props.size() > kMaxElements)
      throw ConfigError(what + " has " + std::to_string(props.size()) + " elements, more than the " +
                        std::to_string(kMaxElements) + " a vector may have");
    for (const auto& kv : props.items()) {
      const auto& p = kv.value();
      if (!p.is_object() || !p.contains("type") || p["type"] != "number")
        throw ConfigError(what + " is not a vector channel (" + s->second.name + "): its property '" + kv.key().substr(0, 80) +
                          "' is " + (p.is_object() && p.contains("type") ? "of type " + p["type"].dump() : "not typed") +
                          ", not a number");
    }
    return schema;
  }

  // The SO elements of topic(), a vector channel, declared from its JSON schema; their names
  // in `names`. Returns the channel's id.
  uint16_t declare_vector(const mcap::Reader& r, const std::string& path, const std::map<std::string, uint16_t>& by_topic,
                          const std::string& topics, std::vector<std::string>& names) {
    auto it = by_topic.find(topic());
    if (it == by_topic.end())
      throw ConfigError("replay: " + path + " has no topic '" + topic() + "'; topics: " + topics);
    const uint16_t vec_channel = it->second;
    const mcap::Channel& ch = r.channels.at(vec_channel);
    const nlohmann::ordered_json schema = vector_schema(r, ch, path);
    std::vector<ElementSpec> elements;
    for (const auto& kv : schema["properties"].items()) {
      ElementSpec e;
      e.name = kv.key();
      names.push_back(e.name);
      if (kv.value().is_object() && kv.value().contains("description") && kv.value()["description"].is_string()) {
        const std::string d = kv.value()["description"].get<std::string>();
        const size_t colon = d.find(": ");
        e.unit = d.rfind("(no unit)", 0) == 0 ? "" : d.substr(0, colon == std::string::npos ? d.size() : colon);
        e.description = "replayed from " + topic();
      }
      elements.push_back(std::move(e));
    }
    so().declare(std::move(elements));
    return vec_channel;
  }
  // The image of message m on track t, decoded and checked against the track's board.
  cv::Mat decode_image(const mcap::Reader& r, const mcap::Message& m, const Track& t, std::string& png) {
    nlohmann::json j;
    if (!json_too_deep(m.data)) j = nlohmann::json::parse(m.data.begin(), m.data.end(), nullptr, false);
    const std::string where = "replay: image " + std::to_string(m.sequence) + " of " + r.channels.at(t.channel).topic;
    if (!j.is_object() || !j.contains("data") || !j["data"].is_string())
      throw ConfigError(where + " is not a foxglove.CompressedImage (no \"data\")");
    if (!base64_decode(j["data"].get<std::string>(), png)) throw ConfigError(where + ": \"data\" is not base64");
    cv::Mat img = cv::imdecode(cv::Mat(1, int(png.size()), CV_8UC1, png.data()), cv::IMREAD_UNCHANGED);
    if (img.empty()) throw ConfigError(where + ": \"data\" is not an image OpenCV can decode");
    if (img.channels() == 3 && vision::image_board_is_rgb(*t.port->board())) cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
    cv::Size board_size;
    int board_type = -1;
    t.port->for_each_buffer([&](cv::Mat& b) {
      board_size = b.size();
      board_type = b.type();
    });
    if (img.size() != board_size || img.type() != board_type)
      throw ConfigError(where + " is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + " with " +
                        std::to_string(img.channels()) + " channel(s), but board '" + t.port->board()->name() + "' holds " +
                        std::to_string(board_size.width) + "x" + std::to_string(board_size.height) + " with " +
                        std::to_string(CV_MAT_CN(board_type)) + " channel(s) of type " + std::to_string(board_type));
    return img;
  }

  void load(const std::string& path) {
    mcap::Reader r(path);
    std::map<std::string, uint16_t> by_topic;
    std::string topics;
    for (const auto& kv : r.channels) {
      by_topic[kv.second.topic] = kv.first;
      topics += (topics.empty() ? "" : ", ") + kv.second.topic;
    }
    int64_t start = recorded_start(r, path);
    uint16_t vec_channel = 0;
    std::vector<std::string> names;
    if (!topic().empty()) vec_channel = declare_vector(r, path, by_topic, topics, names);
    tracks_.clear();
    for (auto& port : images) {
      if (!port.connected()) continue;
      const std::string t = "/blackboards/" + port.board()->name();
      auto it = by_topic.find(t);
      if (it == by_topic.end())
        throw ConfigError("replay: " + path + " has no topic '" + t + "' for port " + port.name() + "; topics: " + topics);
      tracks_.push_back(Track{&port, it->second, {}, {}, 0});
    }
    const double budget = max_preload_mib() * 1048576.0;
    double used = 0;
    std::string png;
    r.read_messages([&](const mcap::Message& m) {
      if (start < 0) start = int64_t(m.log_time);
      const int64_t rel = int64_t(m.log_time) - start;
      if (m.channel_id == vec_channel && vec_channel != 0) {
        nlohmann::json j;
        if (!json_too_deep(m.data)) j = nlohmann::json::parse(m.data.begin(), m.data.end(), nullptr, false);
        if (!j.is_object())
          throw ConfigError("replay: message " + std::to_string(m.sequence) + " of " + topic() + " is not a JSON object");
        vector_times_.push_back(rel);
        for (const auto& n : names) {
          auto it = j.find(n);
          vector_values_.push_back(it != j.end() && it->is_number() ? it->get<double>() : std::nan(""));
        }
        used += double(names.size() * sizeof(double));
      }
      for (Track& t : tracks_) {
        if (m.channel_id != t.channel) continue;
        cv::Mat img = decode_image(r, m, t, png);
        used += double(img.total() * img.elemSize());
        t.times.push_back(rel);
        t.frames.push_back(std::move(img));
      }
      if (used > budget)
        throw ConfigError("replay: " + path + " needs more than max_preload_mib = " + format_param(max_preload_mib()) +
                          " MiB of decoded messages; raise it or record a shorter run");
      return true;
    });
    total_images_ = 0;
    for (const Track& t : tracks_) total_images_ += t.times.size();
  }

  std::vector<int64_t> vector_times_;
  std::vector<double> vector_values_;  // so().size() per message
  std::vector<Track> tracks_;
  size_t next_vector_ = 0;
  bool started_ = false;
  TimePoint start_{0};
  uint64_t played_vectors_ = 0, played_images_ = 0, total_images_ = 0;
};

}  // namespace mca::replay

MCA_REGISTER_MODULE(mca::replay::McapReplay, "replay.Mcap",
                    "plays an MCAP recording back: a vector topic into so, image topics into image boards")
