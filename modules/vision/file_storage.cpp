#include "vision/file_storage.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "mca/error.h"
#include "mca/internal/yaml_events.h"
#include "vision/input_limits.h"

namespace mca::vision {

const StorageNode* StorageNode::find(const std::string& key) const {
  if (!is_map()) return nullptr;
  for (const auto& [k, v] : items)
    if (k == key) return &v;
  return nullptr;
}

bool StorageNode::number(double& out) const {
  if (!is_scalar() || quoted || value.empty()) return false;
  std::string t = value;
  // YAML's spellings of the special values, as OpenCV writes them
  for (auto& c : t) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (t == ".nan") return out = std::nan(""), true;
  if (t == ".inf" || t == "+.inf") return out = HUGE_VAL, true;
  if (t == "-.inf") return out = -HUGE_VAL, true;
  const char* b = value.data();
  const char* e = b + value.size();
  if (*b == '+' && (++b == e || *b == '-' || *b == '+')) return false;
  auto [p, ec] = std::from_chars(b, e, out, std::chars_format::general);
  return ec == std::errc() && p == e;
}

bool StorageNode::whole(long long lo, long long hi, long long& out) const {
  double d;
  if (!number(d) || !std::isfinite(d) || d != std::floor(d) || d < double(lo) || d > double(hi)) return false;
  out = static_cast<long long>(d);
  return true;
}

namespace {

[[noreturn]] void parse_fail(const std::string& file, int line, const std::string& what) {
  throw ConfigError(SourceLocation{file, line, 0}, "cannot parse: " + what);
}

struct Budget {
  const std::string& file;
  size_t nodes = 0;
  void count(int line) {
    if (++nodes > storage_limits::kMaxNodes)
      parse_fail(file, line, "more than " + std::to_string(storage_limits::kMaxNodes) +
                                 " values (aliases counted as what they repeat); OpenCV storage files for calibration and image lists are far smaller");
  }
  void depth(int d, int line) {
    if (d > storage_limits::kMaxDepth)
      parse_fail(file, line, "nested deeper than " + std::to_string(storage_limits::kMaxDepth) + " levels");
  }
};

// ---- YAML and JSON, through yaml-cpp ----

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

StorageNode from_yaml(const YAML::Node& y, Budget& b, int depth) {
  StorageNode n;
  n.line = y.Mark().line + 1;
  b.count(n.line);
  b.depth(depth, n.line);
  const std::string& tag = y.Tag();
  if (ends_with(tag, "opencv-matrix")) n.type_id = "opencv-matrix";
  switch (y.Type()) {
    case YAML::NodeType::Scalar:
      n.value = y.Scalar();
      n.quoted = tag == "!";  // yaml-cpp tags quoted scalars "!"
      break;
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      break;  // an empty value: a scalar ""
    case YAML::NodeType::Sequence:
      n.kind = StorageNode::Kind::kSeq;
      for (const auto& e : y) n.elements.push_back(from_yaml(e, b, depth + 1));
      break;
    case YAML::NodeType::Map:
      n.kind = StorageNode::Kind::kMap;
      for (const auto& kv : y) {
        int line = kv.first.Mark().line + 1;
        if (!kv.first.IsScalar()) parse_fail(b.file, line, "a key must be a single value, not a list or a mapping");
        std::string key = kv.first.Scalar();
        if (n.find(key)) parse_fail(b.file, line, "duplicate key '" + key + "'");
        n.items.emplace_back(key, from_yaml(kv.second, b, depth + 1));
      }
      // JSON form of a matrix: {"type_id": "opencv-matrix", "rows": ..}
      if (const StorageNode* t = n.find("type_id"); t && t->is_scalar()) n.type_id = t->value;
      break;
  }
  return n;
}

StorageNode parse_yaml(std::string text, const std::string& file) {
  // OpenCV writes the directive "%YAML:1.0", which YAML itself spells "%YAML 1.0" and which
  // yaml-cpp does not read: blank it out (the line count stays, so lines stay right).
  size_t start = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  if (text.compare(start, 6, "%YAML:") == 0) {
    size_t eol = text.find('\n', start);
    text.replace(start, (eol == std::string::npos ? text.size() : eol) - start, "");
  }
  YAML::Node doc;
  try {
    // One document: yaml-cpp's LoadAll never ends on some malformed text (a ',' after a
    // top-level flow mapping: fuzzing), so look for a second document event by event.
    std::istringstream in(text);
    YAML::Parser parser(in);
    internal::DocumentStart first;
    if (!parser.HandleNextDocument(first)) parse_fail(file, 1, "the file holds no YAML document");
    if (std::optional<YAML::Mark> second = internal::next_document(parser))
      parse_fail(file, second->line + 1, "text after the document (a second YAML document, or a stray character after it)");
    doc = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    parse_fail(file, e.mark.line + 1, "nested too deeply");
  } catch (const YAML::Exception& e) {
    parse_fail(file, e.mark.is_null() ? 0 : e.mark.line + 1, e.msg);
  }
  Budget b{file};
  return from_yaml(doc, b, 0);
}

// ---- XML ----
//
// The subset OpenCV writes and reads: an optional <?xml ...?> declaration, comments, and one
// root element <opencv_storage>. An element holds either named child elements (a map) or a
// sequence: whitespace-separated values ("quoted" strings allowed) and <_> elements, in
// order. Attributes: type_id. Entities: &lt; &gt; &amp; &quot; &apos; and &#N; / &#xN;.

class XmlReader {
 public:
  XmlReader(const std::string& s, const std::string& file) : s_(s), file_(file), budget_{file} {}

  StorageNode document() {
    skip_misc();
    if (!at("<")) fail("expected the root element <opencv_storage>");
    std::string name;
    StorageNode root = element(0, name);
    if (name != "opencv_storage") fail("the root element is <" + name + ">, expected <opencv_storage>", root.line);
    skip_misc();
    if (i_ < s_.size()) fail("text after the closing </opencv_storage>");
    if (root.is_scalar() && root.value.empty()) root.kind = StorageNode::Kind::kMap;  // <opencv_storage/>
    if (!root.is_map()) fail("<opencv_storage> must hold named elements", root.line);
    return root;
  }

 private:
  const std::string& s_;
  const std::string& file_;
  Budget budget_;
  size_t i_ = 0;
  int line_ = 1;

  [[noreturn]] void fail(const std::string& what, int line = -1) { parse_fail(file_, line < 0 ? line_ : line, what); }
  bool at(const char* t) const { return s_.compare(i_, std::char_traits<char>::length(t), t) == 0; }
  void advance(size_t n = 1) {
    for (size_t k = 0; k < n && i_ < s_.size(); ++k, ++i_)
      if (s_[i_] == '\n') ++line_;
  }
  static bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void skip_space() {
    while (i_ < s_.size() && space(s_[i_])) advance();
  }
  void skip_past(const char* end, const char* what) {
    size_t p = s_.find(end, i_);
    if (p == std::string::npos) fail(std::string("unterminated ") + what);
    advance(p - i_ + std::char_traits<char>::length(end));
  }
  // whitespace, comments, declarations and processing instructions
  void skip_misc() {
    for (;;) {
      skip_space();
      if (at("<!--")) skip_past("-->", "comment '<!--'");
      else if (at("<?")) skip_past("?>", "declaration '<?'");
      else if (at("<!")) skip_past(">", "declaration '<!'");
      else return;
    }
  }
  static bool name_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == ':';
  }
  std::string name() {
    size_t b = i_;
    while (i_ < s_.size() && name_char(s_[i_])) ++i_;
    if (i_ == b) fail("expected an element name after '<'");
    return s_.substr(b, i_ - b);
  }
  // decodes the entities of s_[b, e)
  std::string decode(size_t b, size_t e) {
    std::string out;
    for (size_t k = b; k < e; ++k) {
      if (s_[k] != '&') {
        out += s_[k];
        continue;
      }
      size_t semi = s_.find(';', k);
      if (semi == std::string::npos || semi >= e || semi - k > 10) fail("'&' that does not start an entity (write &amp;)");
      std::string ent = s_.substr(k + 1, semi - k - 1);
      if (ent == "lt") out += '<';
      else if (ent == "gt") out += '>';
      else if (ent == "amp") out += '&';
      else if (ent == "quot") out += '"';
      else if (ent == "apos") out += '\'';
      else if (ent.size() > 1 && ent[0] == '#') {
        bool hex = ent[1] == 'x' || ent[1] == 'X';
        unsigned long v = 0;
        const char* b2 = ent.data() + (hex ? 2 : 1);
        auto [p, ec] = std::from_chars(b2, ent.data() + ent.size(), v, hex ? 16 : 10);
        if (ec != std::errc() || p != ent.data() + ent.size() || v == 0 || v > 0x7F)
          fail("entity '&" + ent + ";' is not an ASCII character");
        out += char(v);
      } else {
        fail("unknown entity '&" + ent + ";'");
      }
      k = semi;
    }
    return out;
  }
  std::string attribute_value() {
    if (i_ >= s_.size() || (s_[i_] != '"' && s_[i_] != '\'')) fail("expected a quoted attribute value");
    char q = s_[i_];
    size_t e = s_.find(q, i_ + 1);
    if (e == std::string::npos) fail("unterminated attribute value");
    std::string v = decode(i_ + 1, e);
    advance(e + 1 - i_);
    return v;
  }
  // the text s_[b, e) split into values; quoted strings are one value each
  void tokens(size_t b, size_t e, int line, std::vector<StorageNode>& out) {
    std::string text = decode(b, e);
    size_t k = 0;
    while (k < text.size()) {
      if (space(text[k])) {
        if (text[k] == '\n') ++line;
        ++k;
        continue;
      }
      StorageNode n;
      n.line = line;
      budget_.count(line);
      if (text[k] == '"') {
        size_t q = text.find('"', k + 1);
        if (q == std::string::npos) fail("unterminated quoted string", line);
        n.value = text.substr(k + 1, q - k - 1);
        n.quoted = true;
        for (char c : n.value) line += c == '\n';
        k = q + 1;
      } else {
        size_t t = k;
        while (t < text.size() && !space(text[t])) ++t;
        n.value = text.substr(k, t - k);
        k = t;
      }
      out.push_back(std::move(n));
    }
  }
  // at '<' of a start tag: parses the element, returns its node, its name in `name`
  StorageNode element(int depth, std::string& tag) {
    StorageNode n;
    n.line = line_;
    budget_.count(line_);
    budget_.depth(depth, line_);
    advance();  // '<'
    tag = name();
    for (;;) {  // attributes
      skip_space();
      if (i_ >= s_.size()) fail("unterminated start tag <" + tag + ">", n.line);
      if (at("/>")) {
        advance(2);
        return n;  // empty: a scalar ""
      }
      if (s_[i_] == '>') {
        advance();
        break;
      }
      std::string a = name();
      skip_space();
      if (i_ >= s_.size() || s_[i_] != '=') fail("expected '=' after attribute '" + a + "'");
      advance();
      skip_space();
      std::string v = attribute_value();
      if (a == "type_id") n.type_id = v;
    }
    std::vector<std::pair<std::string, StorageNode>> named;
    std::vector<StorageNode> seq;
    for (;;) {
      size_t b = i_;
      int line = line_;
      size_t lt = s_.find('<', i_);
      if (lt == std::string::npos) fail("element <" + tag + "> is not closed (expected </" + tag + ">)", n.line);
      advance(lt - i_);
      tokens(b, lt, line, seq);
      if (at("<!--")) {
        skip_past("-->", "comment '<!--'");
      } else if (at("</")) {
        advance(2);
        std::string end = name();
        if (end != tag) fail("</" + end + "> closes <" + tag + "> (opened on line " + std::to_string(n.line) + ")");
        skip_space();
        if (i_ >= s_.size() || s_[i_] != '>') fail("expected '>' after </" + end);
        advance();
        break;
      } else if (at("<!") || at("<?")) {
        fail("unexpected '" + s_.substr(i_, 2) + "' inside <" + tag + ">");
      } else {
        std::string child;
        StorageNode c = element(depth + 1, child);
        if (child == "_") {
          seq.push_back(std::move(c));
        } else {
          for (const auto& [k, v] : named)
            if (k == child) fail("duplicate element <" + child + "> in <" + tag + ">", c.line);
          named.emplace_back(child, std::move(c));
        }
      }
    }
    if (!named.empty() && !seq.empty())
      fail("<" + tag + "> mixes named elements with values or <_> items", n.line);
    if (!named.empty()) {
      n.kind = StorageNode::Kind::kMap;
      n.items = std::move(named);
    } else if (seq.size() == 1 && seq[0].is_scalar() && seq[0].type_id.empty() && n.type_id.empty()) {
      // one value: a scalar (a sequence of one is written as <_>value</_> or with two values)
      StorageNode v = std::move(seq[0]);
      n.value = std::move(v.value);
      n.quoted = v.quoted;
    } else if (!seq.empty()) {
      n.kind = StorageNode::Kind::kSeq;
      n.elements = std::move(seq);
    }
    return n;
  }
};

}  // namespace

StorageNode parse_storage(const std::string& text, const std::string& file) {
  size_t k = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  while (k < text.size() && std::isspace(static_cast<unsigned char>(text[k]))) ++k;
  if (k < text.size() && text[k] == '<') return XmlReader(text, file).document();
  return parse_yaml(text, file);
}

StorageNode read_storage(const std::string& path, const std::string& what) {
  Status text = check_text_file(path, limits::kMaxTextFileBytes, what);
  const std::string& why = text.message();
  if (!text) {
    if (why.find("does not exist") != std::string::npos) throw ConfigError(SourceLocation{path, 0, 0}, "cannot read " + what + " (it does not exist)");
    throw ConfigError(SourceLocation{path, 0, 0}, "cannot read " + what + ": " + why);
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) throw ConfigError(SourceLocation{path, 0, 0}, "cannot read " + what);
  try {
    return parse_storage(ss.str(), path);
  } catch (const ConfigError& e) {
    // "cannot parse: ..." becomes "cannot parse <what>: ..."
    std::string m = e.message();
    if (m.rfind("cannot parse: ", 0) == 0) m = "cannot parse " + what + ": " + m.substr(14);
    throw ConfigError(e.where(), m);
  }
}

StorageMatrix read_storage_matrix(const StorageNode& n, const std::string& file, const std::string& key, int max_side) {
  auto fail = [&](int line, const std::string& what) -> void {
    throw ConfigError(SourceLocation{file, line, 0}, "calibration key '" + key + "': " + what);
  };
  if (!n.is_map()) fail(n.line, "not a matrix (expected !!opencv-matrix with rows, cols, dt, data)");
  const StorageNode *rows = n.find("rows"), *cols = n.find("cols"), *dt = n.find("dt"), *data = n.find("data");
  long long r = 0, c = 0;
  if (!rows || !cols || !rows->whole(1, max_side, r) || !cols->whole(1, max_side, c))
    fail(n.line, "not a calibration matrix (rows and cols must be whole numbers in 1.." + std::to_string(max_side) + ")");
  if (!dt || !dt->is_scalar()) fail(n.line, "not a matrix (no element type 'dt')");
  // dt is the element type: an optional channel count and one of u c w s i f d (h: half)
  const std::string& t = dt->value;
  if (t.size() != 1 || std::string("ucwsifdh").find(t[0]) == std::string::npos)
    fail(dt->line, "element type dt: '" + t + "' is not one of u, c, w, s, i, f, d (one channel)");
  if (!data) fail(n.line, "not a matrix (no 'data')");
  std::vector<const StorageNode*> values;
  if (data->is_seq()) {
    for (const auto& e : data->elements) values.push_back(&e);
  } else if (data->is_scalar() && !data->value.empty()) {
    values.push_back(data);
  }
  if (values.size() != size_t(r * c))
    fail(data->line, "data holds " + std::to_string(values.size()) + " values, rows x cols = " + std::to_string(r * c));
  StorageMatrix m;
  m.rows = int(r);
  m.cols = int(c);
  for (const StorageNode* v : values) {
    double d;
    if (!v->number(d)) fail(v->line, "data value '" + v->value + "' is not a number");
    // as OpenCV reads it: a float matrix holds floats (what it wrote with 9 digits)
    m.data.push_back(t[0] == 'f' ? double(static_cast<float>(d)) : d);
  }
  return m;
}

}  // namespace mca::vision
