// tactile.HeatMap's files are bounded: the newest keep_files tactile_*.png stay in output_dir
// (what an earlier run left there counted), older ones go, other files are left alone, and
// stop() says "wrote N files, M MB to DIR".
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>

#include "mca/part.h"
#include "mca/registry.h"

using namespace mca;
namespace fs = std::filesystem;

namespace {
size_t count_prefixed(const fs::path& dir, const std::string& prefix) {
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().rfind(prefix, 0) == 0;
  return n;
}
}  // namespace

TEST(HeatMapOutput, KeepsTheNewestFilesAndSaysWhatItWrote) {
  const fs::path dir = fs::temp_directory_path() / ("mca_hm_keep_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int i = 0; i < 3; ++i) {  // an earlier run's files, older than anything written now
    std::ofstream(dir / ("tactile_old" + std::to_string(i) + ".png")) << "x";
    fs::last_write_time(dir / ("tactile_old" + std::to_string(i) + ".png"), fs::file_time_type::clock::now() - std::chrono::hours(1 + i));
  }
  std::ofstream(dir / "notes.txt") << "not ours";
  Part part("t");
  part.add_loop("hand", LoopConfig{std::chrono::milliseconds(5)});
  part.add_group("hand", "hand").add("heatmap", Registry::instance().find_module("tactile.HeatMap")->make(), "tactile.HeatMap");
  part.set_initial_parameter("hand.heatmap.output_dir", dir.string());
  part.set_initial_parameter("hand.heatmap.every_n", "1");
  part.set_initial_parameter("hand.heatmap.keep_files", "5");
  part.use_sim_clock(true);
  testing::internal::CaptureStderr();
  part.start();
  part.run_for(std::chrono::milliseconds(100));  // 20 cycles, a file each
  part.stop();                                   // and the last
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(count_prefixed(dir, "tactile_"), 5u);
  EXPECT_FALSE(fs::exists(dir / "tactile_old0.png"));
  EXPECT_TRUE(fs::exists(dir / "tactile_last.png"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("hand.heatmap: wrote ([0-9]+) files, [0-9]+\\.[0-9] MB to " + dir.string() +
                                                   " \\(the newest 5 tactile_\\* kept\\)")))
      << err;
  EXPECT_GE(std::stoi(m[1]), 15);
  fs::remove_all(dir);
}
