// A pass over a YAML text one document at a time, events ignored: to find a second document
// (or a syntax error) before the text is loaded, since yaml-cpp's LoadAll never ends on some
// malformed text. Shared by the config loader, the launch file reader and the vision
// library's file storage; internal (not installed), since it names yaml-cpp.
#pragma once
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <optional>
#include <string>

namespace mca::internal {

// Ignores every event but the start of a document: `seen` and where the first one started.
class DocumentStart : public YAML::EventHandler {
 public:
  bool seen = false;
  YAML::Mark mark;

  void OnDocumentStart(const YAML::Mark& m) override {
    if (!seen) mark = m;
    seen = true;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// After `parser` has handled the first document: where the next one starts, if there is one.
// Throws what the parser throws (YAML::ParserException) on a syntax error in between.
inline std::optional<YAML::Mark> next_document(YAML::Parser& parser) {
  DocumentStart next;
  if (!parser.HandleNextDocument(next)) return std::nullopt;
  return next.mark;
}

}  // namespace mca::internal
