// vision.Overlay's files are bounded: an hour's run leaves the newest keep_files
// overlay_*.png in output_dir, not one file per matched frame, and says what it wrote.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <regex>

#include "mca/config.h"
#include "support/source_path.h"

using namespace mca;
namespace fs = std::filesystem;

TEST(OverlayOutput, KeepsTheNewestFilesAndSaysWhatItWrote) {
  const fs::path dir = fs::temp_directory_path() / ("mca_ov_keep_" + std::to_string(getpid()));
  fs::remove_all(dir);
  LoadOptions o;
  o.sets = {"vision.overlay.output_dir=" + dir.string(), "vision.overlay.every_n=1", "vision.overlay.keep_files=3"};
  auto part = load_part(mca::test::source_path("config/stereo_grasp.yaml"), o);
  part->use_sim_clock(true);
  testing::internal::CaptureStderr();
  part->start();
  part->run_for(std::chrono::seconds(1));
  part->stop();
  const std::string err = testing::internal::GetCapturedStderr();
  const Module& ov = part->get("vision.overlay");
  const double written = ov.so()[*ov.so().find("written")];
  EXPECT_GE(written, 5.0) << err;
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().filename().string().rfind("overlay_", 0) == 0;
  EXPECT_EQ(files, 3u);
  EXPECT_TRUE(fs::exists(dir / "overlay_last.png"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("vision.overlay: wrote ([0-9]+) files, [0-9]+\\.[0-9] MB to " + dir.string() +
                                                   " \\(the newest 3 overlay_\\* kept\\)")))
      << err;
  EXPECT_EQ(std::stod(m[1]), written + 1);  // and the last
  fs::remove_all(dir);
}
