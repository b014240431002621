#include "mca/edge.h"

#include <cctype>

#include "part_internal.h"

namespace mca {

const char* to_string(EdgeKind k) {
  switch (k) {
    case EdgeKind::kSense: return "sense";
    case EdgeKind::kControl: return "control";
    case EdgeKind::kSenseToControl: return "sense->control";
    case EdgeKind::kControlToSense: return "control->sense (1-cycle delay)";
  }
  return "?";
}

static std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

Endpoint parse_endpoint(const std::string& text_in, const SourceLocation& where) {
  Endpoint ep;
  std::string text = trim(text_in);
  ep.text = text;
  auto fail = [&](const std::string& why) {
    throw ConfigError(where, "bad edge endpoint '" + text + "': " + why +
                                 "; expected 'module.so', 'module.so.element', 'module.so[0:4]' or "
                                 "'module.so[a, b]' (vectors: si, so, ci, co)");
  };
  std::string head = text;
  size_t lb = text.find('[');
  if (lb != std::string::npos) {
    if (text.back() != ']') fail("'[' without a closing ']' at the end");
    head = text.substr(0, lb);
    std::string inner = text.substr(lb + 1, text.size() - lb - 2);
    ep.has_selection = true;
    size_t start = 0;
    while (start <= inner.size()) {
      size_t comma = inner.find(',', start);
      std::string item = trim(inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (item.empty()) fail("empty item in the element list");
      ep.items.push_back(item);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  std::vector<std::string> tok = detail::split_path(head);
  for (const auto& t : tok)
    if (t.empty()) fail("empty name between dots");
  size_t n = tok.size();
  if (n >= 3 && parse_vector_kind(tok[n - 2]) && !ep.has_selection) {
    ep.kind = *parse_vector_kind(tok[n - 2]);
    ep.has_selection = true;
    ep.items = {tok[n - 1]};
    ep.path.assign(tok.begin(), tok.end() - 2);
  } else if (n >= 2 && parse_vector_kind(tok[n - 1])) {
    ep.kind = *parse_vector_kind(tok[n - 1]);
    ep.path.assign(tok.begin(), tok.end() - 1);
  } else {
    fail("no vector name (si, so, ci or co) after the module path");
  }
  for (size_t i = 0; i < ep.path.size(); ++i)
    if (ep.path[i] == "self" && (i > 0 || ep.path.size() > 1)) fail("'self' must stand alone before the vector");
  return ep;
}

Mailbox::Mailbox(size_t n) : n_(n), buf_(3 * (n ? n : 1), 0.0) {}

void Mailbox::publish() {
  back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & 3u;
  published_.fetch_add(1, std::memory_order_relaxed);
}

const double* Mailbox::take() {
  if (!(middle_.load(std::memory_order_acquire) & kFresh)) return nullptr;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & 3u;
  return &buf_[size_t(front_) * n_];
}

EdgeCopy::EdgeCopy(const DataVector* src, DataVector* dst, std::vector<uint32_t> src_idx,
                   std::vector<uint32_t> dst_idx)
    : src_(src), dst_(dst), src_idx_(std::move(src_idx)), dst_idx_(std::move(dst_idx)), n_(src_idx_.size()) {
  contiguous_ = n_ > 0;
  for (size_t k = 1; k < n_; ++k)
    if (src_idx_[k] != src_idx_[0] + k || dst_idx_[k] != dst_idx_[0] + k) contiguous_ = false;
  if (n_) {
    src_off_ = src_idx_[0];
    dst_off_ = dst_idx_[0];
  }
}

void EdgeCopy::make_cross_loop() { mailbox_ = std::make_unique<Mailbox>(n_); }

std::string EdgeInfo::label() const {
  auto pair = [](const std::pair<std::string, std::string>& p) { return p.first == p.second ? p.first : p.first + "->" + p.second; };
  if (elements.size() > 6)  // long vectors (tactile pads): the ends and the count
    return std::to_string(elements.size()) + " elements: " + pair(elements.front()) + " .. " + pair(elements.back());
  std::string s;
  for (const auto& p : elements) {
    if (!s.empty()) s += ", ";
    s += p.first == p.second ? p.first : p.first + "->" + p.second;
  }
  return s;
}

}  // namespace mca
