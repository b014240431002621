// A module output's files in a folder, bounded to the newest few (mca/output_files.h).
#include "mca/output_files.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace mca {

OutputFiles::OutputFiles(std::string dir, std::string prefix, size_t keep)
    : dir_(std::move(dir)), prefix_(std::move(prefix)), keep_(std::max<size_t>(keep, 1)) {
  std::error_code ec;
  std::vector<std::pair<fs::file_time_type, std::string>> found;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix_.size(), prefix_) != 0 || !it->is_regular_file(ec)) continue;
    found.emplace_back(it->last_write_time(ec), name);
  }
  std::sort(found.begin(), found.end());
  for (auto& f : found) kept_.push_back(std::move(f.second));
}

void OutputFiles::wrote(const std::string& path) {
  std::error_code ec;
  const std::string name = fs::path(path).filename().string();
  ++written_;
  const auto size = fs::file_size(path, ec);
  if (!ec) bytes_ += size;
  kept_.erase(std::remove(kept_.begin(), kept_.end(), name), kept_.end());  // written again: the newest now
  kept_.push_back(name);
  while (kept_.size() > keep_) {
    if (fs::remove(fs::path(dir_) / kept_.front(), ec)) ++removed_;
    kept_.pop_front();
  }
}

std::string OutputFiles::summary() const {
  char mb[32];
  std::snprintf(mb, sizeof mb, "%.1f", double(bytes_) / 1e6);
  return "wrote " + std::to_string(written_) + " file" + (written_ == 1 ? "" : "s") + ", " + mb + " MB to " + dir_ +
         " (the newest " + std::to_string(keep_) + " " + prefix_ + "* kept)";
}

}  // namespace mca
