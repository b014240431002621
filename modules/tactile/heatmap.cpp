// tactile.HeatMap: PNG heat maps of the tactile pads with the cell values, like the paper's
// Fig. 6 (a, b). Under the simulated clock every n-th cycle is written synchronously; on the
// real clock only the last frame is written, at stop (file I/O stays out of the loop). A write
// that fails (a read-only folder, a full disk) is counted, said once on stderr and shown in
// the summary's i/o health.
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mca/config.h"
#include "mca/registry.h"
#include "tactile/patch.h"

namespace fs = std::filesystem;

namespace mca::tactile {

class HeatMap : public Module {
 public:
  SiBlock cells{this};  // pads x rows x cols cells f<pad>_<row>_<col>, declared in configure()

  Parameter<std::string> output_dir{this, "output_dir", "out/tactile", ParamInfo().describe("folder for the PNGs (created)")};
  Parameter<int> every_n{this, "every_n", 0, ParamInfo().min(0).describe("simulated clock: every n-th cycle; 0 = the last only").runtime()};
  Parameter<int> pads{this, "pads", 2, ParamInfo().range(1, 8).describe("pads side by side")};
  Parameter<int> rows{this, "rows", 7, ParamInfo().range(1, 64)};
  Parameter<int> cols{this, "cols", 8, ParamInfo().range(1, 64)};
  Parameter<int> cell_px{this, "cell_px", 48, ParamInfo().range(8, 200).unit("px").describe("size of a cell in the image")};

  void configure() override {
    cells.declare(pad_cells(pads(), rows(), cols()), "cells");
    std::error_code ec;
    fs::create_directories(output_dir(), ec);
    if (ec || !fs::is_directory(output_dir())) throw ConfigError("cannot create the heat map folder '" + output_dir() + "'");
  }
  void sense() override {
    const int n = every_n();
    if (simulated_clock() && n > 0 && cycle() % uint64_t(n) == 0) write("tactile_" + std::to_string(cycle()) + ".png");
  }
  void stop() override { write("tactile_last.png"); }
  void health(std::ostream& os) const override {
    os << "png writes " << writes_ << ", failed " << failures_;
    if (failures_) os << " (first: " << first_failure_ << ")";
  }

 private:
  void write(const std::string& name) {
    const int R = rows(), C = cols(), P = pads(), k = cell_px(), gap = k / 2;
    cv::Mat gray(R * k, P * C * k + (P - 1) * gap, CV_8UC1, cv::Scalar(0));
    for (int p = 0; p < P; ++p)
      for (int r = 0; r < R; ++r)
        for (int c = 0; c < C; ++c) {
          double v = cells[size_t((p * R + r) * C + c)];
          cv::rectangle(gray, cv::Rect(p * (C * k + gap) + c * k, r * k, k, k), cv::Scalar(std::clamp(v / 4095.0 * 255.0 * 2.0, 0.0, 255.0)), cv::FILLED);
        }
    cv::Mat img;
    cv::applyColorMap(gray, img, cv::COLORMAP_JET);
    for (int p = 0; p < P; ++p)
      for (int r = 0; r < R; ++r)
        for (int c = 0; c < C; ++c) {
          int v = int(cells[size_t((p * R + r) * C + c)]);
          cv::putText(img, std::to_string(v), cv::Point(p * (C * k + gap) + c * k + 3, r * k + k / 2 + 4), cv::FONT_HERSHEY_PLAIN,
                      0.8, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
        }
    const std::string file = (fs::path(output_dir()) / name).string();
    bool ok = false;
    std::string why = "cv::imwrite failed";
    try {
      ok = cv::imwrite(file, img);
    } catch (const cv::Exception& e) {
      why = e.what();
    }
    ++writes_;
    if (ok) return;
    if (++failures_ == 1) {
      first_failure_ = "cannot write '" + fs::absolute(file).string() + "': " + why;
      std::cerr << "mca: " << path() << " (tactile.HeatMap): " << first_failure_
                << " (further failures are counted in the summary)\n";
    }
  }
  uint64_t writes_ = 0, failures_ = 0;
  std::string first_failure_;
};

}  // namespace mca::tactile

MCA_REGISTER_MODULE(mca::tactile::HeatMap, "tactile.HeatMap", "PNG heat maps of the tactile pads with their cell values (Fig. 6 a, b)")
