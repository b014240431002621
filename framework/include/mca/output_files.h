// The files one output of a module writes into a folder (overlays, heat maps), bounded: the
// newest `keep` files whose names start with the output's prefix stay, older ones are removed
// as new ones come, counting the files an earlier run left there, so that runs of any length
// never fill a disk. Counts what it wrote for the summary line "wrote N files, M MB to DIR".
// Not for the loop's thread on the real clock (it touches the disk): call it where the files
// are written.
#pragma once
#include <cstdint>
#include <deque>
#include <string>

namespace mca {

class OutputFiles {
 public:
  // Takes stock of `dir`'s files starting with `prefix` (oldest first); keep >= 1.
  OutputFiles(std::string dir, std::string prefix, size_t keep);
  // A file written (again) at `path`: counted, and the oldest beyond `keep` removed.
  void wrote(const std::string& path);
  // "wrote 12 files, 3.4 MB to out/grasp_part (the newest 100 overlay_* kept)".
  std::string summary() const;
  uint64_t files_written() const { return written_; }
  uint64_t files_removed() const { return removed_; }

 private:
  std::string dir_, prefix_;
  size_t keep_;
  std::deque<std::string> kept_;  // file names, oldest first
  uint64_t written_ = 0, bytes_ = 0, removed_ = 0;
};

}  // namespace mca
