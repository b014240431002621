// A config file as text and as one checked YAML document (config_loader.h).
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "config_loader.h"
#include "mca/internal/yaml_events.h"
#include "mca/yaml_document.h"

namespace fs = std::filesystem;

namespace mca::config_detail {

// Reads a config file as text: only regular files of a sane size; CR-only and CRLF line
// endings become LF (yaml-cpp reads neither a lone CR as a line break). Every problem is a
// ConfigError at `from` (the include line) or at the file itself.
std::string read_config_text(const std::string& file, const SourceLocation& from) {
  const SourceLocation here = from.known() ? from : SourceLocation{file, 0, 0};
  const std::string what = from.known() ? "included file '" + file + "'" : "config file '" + file + "'";
  std::error_code ec;
  fs::file_status st = fs::status(fs::path(file), ec);
  if (ec || !fs::exists(st)) {
    if (!ec || ec == std::errc::no_such_file_or_directory) throw ConfigError(here, what + " does not exist");
    std::string hint;
    if (ec == std::errc::filename_too_long)
      hint = " (a file name has at most 255 characters; is an 'include:' list mis-indented into one value?)";
    throw ConfigError(here, "cannot open " + what + ": " + ec.message() + hint);
  }
  if (fs::is_directory(st)) throw ConfigError(here, what + " is a directory, not a file");
  if (!fs::is_regular_file(st)) throw ConfigError(here, what + " is not a regular file");
  const std::uintmax_t size = fs::file_size(fs::path(file), ec);
  if (ec) throw ConfigError(here, "cannot read " + what + ": " + ec.message());
  if (size > kMaxFileBytes)
    throw ConfigError(here, what + " is too large (" + std::to_string(size) + " bytes; a config file has at most " +
                                std::to_string(kMaxFileBytes >> 20) + " MiB)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(here, "cannot read " + what);
  std::string text;
  text.resize(size_t(size));
  in.read(&text[0], std::streamsize(size));
  text.resize(size_t(in.gcount()));
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r') {
      out += '\n';
      if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

namespace {

// A first pass over the parser's events, before the document is built: duplicate keys in
// any mapping (yaml-cpp keeps them silently), keys that are not single values, nesting
// depth, the size of the document with its aliases expanded, and a second document.
class Checker : public YAML::EventHandler {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override {
    leaf(m, "", true);
    done(anchor, 1, "", true);
  }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t anchor) override {
    auto sc = scalar_anchor_.find(anchor);
    const bool is_scalar = sc != scalar_anchor_.end();
    begin(m, is_scalar ? sc->second : "", is_scalar, "an alias of a list or mapping");
    auto sz = anchor_size_.find(anchor);
    add(m, sz == anchor_size_.end() ? 1 : sz->second);
    finish();
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, const std::string& value) override {
    leaf(m, value, true);
    done(anchor, 1, value, true);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(m, false, anchor, "a list");
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(m, true, anchor, "a mapping");
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool is_map;
    bool expect_key = true;
    size_t start_total;
    YAML::anchor_t anchor;
    std::unordered_map<std::string, int> keys;  // key -> line (1-based)
    bool under_modules = false;                 // the value of a 'modules:' key
    std::string last_key;                       // the key whose value comes next
  };

  SourceLocation at(const YAML::Mark& m) const { return SourceLocation{file_, m.line + 1, m.column + 1}; }

  void add(const YAML::Mark& m, size_t n) {
    total_ += n;
    if (total_ > kMaxYamlNodes)
      throw ConfigError(at(m), "the file expands to more than " + std::to_string(kMaxYamlNodes) +
                                   " YAML values (aliases '*name' counted as what they repeat); a config is far smaller");
  }

  // A node begins: as a key of the enclosing mapping, it must be a single value and new there.
  void begin(const YAML::Mark& m, const std::string& key, bool is_scalar, const char* kind) {
    if (stack_.empty() || !stack_.back().is_map || !stack_.back().expect_key) return;
    if (!is_scalar) throw ConfigError(at(m), std::string("a key must be a single value, not ") + kind);
    stack_.back().last_key = key;
    auto ins = stack_.back().keys.emplace(key, m.line + 1);
    // A module named twice is left to the group, whose message names the group and both lines.
    if (!ins.second && !stack_.back().under_modules)
      throw ConfigError(at(m), "duplicate key '" + key + "' (first at line " + std::to_string(ins.first->second) +
                                   "); a key may appear once in a mapping");
  }
  // A node ends: the enclosing mapping now expects a value after a key, a key after a value.
  void finish() {
    if (!stack_.empty() && stack_.back().is_map) stack_.back().expect_key = !stack_.back().expect_key;
  }
  void leaf(const YAML::Mark& m, const std::string& value, bool is_scalar) {
    begin(m, value, is_scalar, "a list or mapping");
    add(m, 1);
  }
  void done(YAML::anchor_t anchor, size_t size, const std::string& value, bool is_scalar) {
    if (anchor) {
      anchor_size_[anchor] = size;
      if (is_scalar) scalar_anchor_[anchor] = value;
    }
    finish();
  }
  void open(const YAML::Mark& m, bool is_map, YAML::anchor_t anchor, const char* kind) {
    begin(m, "", false, kind);
    add(m, 1);
    if (stack_.size() >= kMaxDepth)
      throw ConfigError(at(m), "lists and mappings are nested more than " + std::to_string(kMaxDepth) + " levels deep");
    const bool under_modules = is_map && !stack_.empty() && stack_.back().is_map && stack_.back().last_key == "modules";
    stack_.push_back(Frame{is_map, true, total_ - 1, anchor, {}, under_modules, {}});
  }
  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    if (f.anchor) anchor_size_[f.anchor] = total_ - f.start_total;
    finish();
  }

  std::string file_;
  std::vector<Frame> stack_;
  size_t total_ = 0;
  std::unordered_map<YAML::anchor_t, size_t> anchor_size_;
  std::unordered_map<YAML::anchor_t, std::string> scalar_anchor_;
};

}  // namespace

// Parses `text` (the contents of `file`) into one YAML document, after the Checker's pass.
YAML::Node parse_config_text(const std::string& file, const std::string& text, const std::string& what) {
  auto loc = [&](const YAML::Mark& m) { return SourceLocation{file, m.line + 1, m.column + 1}; };
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    Checker checker(file);
    if (!parser.HandleNextDocument(checker)) return YAML::Node();
    if (std::optional<YAML::Mark> second = internal::next_document(parser))
      throw ConfigError(loc(*second), "a second YAML document ('---'); " + what + " holds one");
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw ConfigError(loc(e.mark), "lists and mappings are nested deeper than the YAML parser allows (" +
                                       std::to_string(e.depth()) + " levels)");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(loc(e.mark), "YAML syntax error: " + e.msg);
  }
}

}  // namespace mca::config_detail

namespace mca {

YAML::Node parse_yaml_document(const std::string& file, const std::string& text, const std::string& what) {
  return config_detail::parse_config_text(file, text, what);
}

}  // namespace mca
