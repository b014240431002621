// Fuzz target: the image list of `mca calibrate --list` (tool::read_list). The first byte
// picks the file name: even (e.g. 'T') a text list, list.txt; odd (e.g. 'Y') an OpenCV
// <imagelist>, list.yml (FileStorage then picks YAML, XML or JSON by content). The rest is the
// file. std::runtime_error is its documented error; any other exception is a finding.
#include "fuzz_util.h"
#include "stereo_files.h"

namespace {

void one(const std::string& path) {
  try {
    (void)mca::tool::read_list(path);
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("image_list", &e);
  } catch (...) {
    mca::fuzz::unexpected("image_list", nullptr);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  one(mca::fuzz::write_input(data[0] % 2 ? "list.yml" : "list.txt", data + 1, size - 1));
  return 0;
}
