// A reader of our own for OpenCV FileStorage documents (calibration files, image lists):
// the YAML form (`%YAML:1.0`, `!!opencv-matrix`), its JSON form and the XML form
// (`<opencv_storage>`, `type_id="opencv-matrix"`). OpenCV 4.6's own parser dereferences
// NULL or spins on some malformed text (found by fuzzing, tests/fuzz/crashes/calibration
// and image_list), so files are never parsed by it in-process; OpenCV still writes them
// (StereoRig::save), and what it writes reads back here (tests/vision/test_file_storage.cpp).
//
// Every node keeps its line, so that errors name file:line. Parsing is bounded: nesting
// depth, node count (aliases expanded) and the file size (check_text_file) are limited.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace mca::vision {

struct StorageNode {
  enum class Kind { kScalar, kMap, kSeq };
  Kind kind = Kind::kScalar;
  std::string value;        // the scalar's text
  bool quoted = false;      // a quoted scalar is a string, never a number
  std::string type_id;      // "opencv-matrix" for `!!opencv-matrix` or type_id="opencv-matrix"
  int line = 0;             // 1-based
  std::vector<std::pair<std::string, StorageNode>> items;  // kMap, in file order
  std::vector<StorageNode> elements;                        // kSeq

  bool is_map() const { return kind == Kind::kMap; }
  bool is_seq() const { return kind == Kind::kSeq; }
  bool is_scalar() const { return kind == Kind::kScalar; }
  // The value under `key` of a map; nullptr when absent or when this is not a map.
  const StorageNode* find(const std::string& key) const;
  // An unquoted scalar that is a number (YAML's .inf/.nan included); false otherwise.
  bool number(double& out) const;
  // A scalar that is a whole number within [lo, hi].
  bool whole(long long lo, long long hi, long long& out) const;
};

namespace storage_limits {
constexpr int kMaxDepth = 64;           // nesting of maps and sequences
constexpr size_t kMaxNodes = 2000000;   // nodes of one document, aliases expanded
}  // namespace storage_limits

// Parses `text` (the contents of `file`; used in messages only). The root is the top-level
// map (or, for YAML, whatever the document holds). Throws ConfigError(file:line) with what
// was expected.
StorageNode parse_storage(const std::string& text, const std::string& file);

// Checks `path` with check_text_file (regular, bounded, no NUL), reads and parses it.
// `what` names the file in messages ("calibration file", "image list").
StorageNode read_storage(const std::string& path, const std::string& what);

// A matrix node (`!!opencv-matrix` map with rows, cols, dt, data): its values, row-major.
// Throws ConfigError naming file:line and `key`; rows and cols must lie in 1..max_side and
// the element type must have one channel.
struct StorageMatrix {
  int rows = 0, cols = 0;
  std::vector<double> data;
};
StorageMatrix read_storage_matrix(const StorageNode& n, const std::string& file, const std::string& key, int max_side);

}  // namespace mca::vision
