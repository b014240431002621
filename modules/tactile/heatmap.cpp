// tactile.HeatMap: PNG heat maps of the tactile pads with the cell values, like the paper's
// Fig. 6 (a, b). Under the simulated clock every n-th cycle is written synchronously; on the
// real clock only the last frame is written, at stop (file I/O stays out of the loop). A write
// that fails (a read-only folder, a full disk) is counted, said once on stderr and shown in
// the summary's i/o health.
// With its `image` port bound to a blackboard of type `tactile_pads`, it also publishes the
// pads every image_every_n-th cycle as one record, a channel of live views and recordings:
// foxglove.RawImage, mono8, the pads side by side (8 px per cell, 4 px apart), brightness as
// in the PNGs (twice the 12-bit count, clamped).
#include <cstring>
#include <filesystem>
#include <memory>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mca/channels.h"
#include "mca/config.h"
#include "mca/output_files.h"
#include "mca/registry.h"
#include "tactile/patch.h"
#include "mca/say.h"

namespace fs = std::filesystem;

namespace mca::tactile {

namespace {

// The pads of one cycle (blackboard type `tactile_pads`): fixed size, copied without allocation.
struct TactilePads {
  static constexpr int kMaxCells = 4096;
  int pads = 0, rows = 0, cols = 0;
  uint16_t cells[kMaxCells];  // pad-major, row-major counts
};
static_assert(std::is_trivially_copyable_v<TactilePads>, "a raw snapshot is a memcpy");

constexpr int kCellPx = 8, kGapPx = 4;

void pads_encode(const unsigned char* raw, size_t n, const std::string& frame_id, uint64_t stamp, std::string& o) {
  if (n != sizeof(TactilePads)) throw std::runtime_error("tactile pads snapshot of the wrong size");
  auto s = std::make_unique<TactilePads>();
  std::memcpy(static_cast<void*>(s.get()), raw, sizeof(TactilePads));
  const int P = std::clamp(s->pads, 0, 8), R = std::clamp(s->rows, 0, 64), C = std::clamp(s->cols, 0, 64);
  if (P * R * C > TactilePads::kMaxCells) throw std::runtime_error("tactile pads snapshot with too many cells");
  const int w = P ? P * C * kCellPx + (P - 1) * kGapPx : 0, h = R * kCellPx;
  std::vector<unsigned char> img(size_t(w) * size_t(h), 0);
  for (int p = 0; p < P; ++p)
    for (int r = 0; r < R; ++r)
      for (int c = 0; c < C; ++c) {
        const double v = s->cells[(p * R + r) * C + c];
        const auto g = static_cast<unsigned char>(std::clamp(v / 4095.0 * 255.0 * 2.0, 0.0, 255.0));
        for (int y = 0; y < kCellPx; ++y)
          std::memset(&img[size_t(r * kCellPx + y) * size_t(w) + size_t(p * (C * kCellPx + kGapPx) + c * kCellPx)], g, kCellPx);
      }
  o += "{\"timestamp\":{\"sec\":" + std::to_string(stamp / 1000000000ULL) + ",\"nsec\":" + std::to_string(stamp % 1000000000ULL) +
       "},\"frame_id\":";
  append_json_string(o, frame_id);
  o += ",\"width\":" + std::to_string(w) + ",\"height\":" + std::to_string(h) + ",\"encoding\":\"mono8\",\"step\":" +
       std::to_string(w) + ",\"data\":\"" + base64_encode(img.data(), img.size()) + "\"}";
}

std::shared_ptr<const BoardCodec> pads_codec() {
  auto c = std::make_shared<BoardCodec>();
  c->schema_name = "foxglove.RawImage";
  c->schema_encoding = "jsonschema";
  c->schema = foxglove_schema("foxglove.RawImage");
  c->snapshot_size = [](const BlackboardBase&) { return sizeof(TactilePads); };
  c->snapshot = &plain_board_snapshot<TactilePads>;
  c->encode = &pads_encode;
  return c;
}

const detail::BlackboardRegistrar pads_reg(BlackboardType{
    "tactile_pads", "tactile pads of one cycle (written by tactile.HeatMap), as a foxglove.RawImage channel",
    std::type_index(typeid(TactilePads)), &detail::make_plain_board<TactilePads>, pads_codec()});

}  // namespace

class HeatMap : public Module {
 public:
  SiBlock cells{this};  // pads x rows x cols cells f<pad>_<row>_<col>, declared in configure()
  BlackboardWriter<TactilePads> image{this, "image", "the pads every image_every_n-th cycle (a RawImage channel of live views and recordings)", false};

  Parameter<std::string> output_dir{this, "output_dir", "out/tactile", ParamInfo().describe("folder for the PNGs (created)")};
  Parameter<int> every_n{this, "every_n", 0, ParamInfo().min(0).describe("simulated clock: every n-th cycle; 0 = the last only").runtime()};
  Parameter<int> keep_files{this, "keep_files", 100,
                            ParamInfo().min(1).describe("the newest this many tactile_*.png stay in output_dir; older ones are removed")};
  Parameter<int> pads{this, "pads", 2, ParamInfo().range(1, 8).describe("pads side by side")};
  Parameter<int> rows{this, "rows", 7, ParamInfo().range(1, 64)};
  Parameter<int> cols{this, "cols", 8, ParamInfo().range(1, 64)};
  Parameter<int> cell_px{this, "cell_px", 48, ParamInfo().range(8, 200).unit("px").describe("size of a cell in the image")};
  Parameter<int> image_every_n{this, "image_every_n", 4, ParamInfo().min(1).describe("the image port: every n-th cycle").runtime()};

  void configure() override {
    // OpenCV on the calling (hand loop) thread, no pool of unnamed workers: as the vision
    // modules do (vision/opencv_threads.h says why).
    cv::setNumThreads(0);
    cells.declare(pad_cells(pads(), rows(), cols()), "cells");
    if (image.connected() && pads() * rows() * cols() > TactilePads::kMaxCells)
      throw ConfigError("the image port takes at most " + std::to_string(TactilePads::kMaxCells) + " cells, not " +
                        std::to_string(pads() * rows() * cols()) + " (pads x rows x cols)");
    std::error_code ec;
    fs::create_directories(output_dir(), ec);
    if (ec || !fs::is_directory(output_dir())) throw ConfigError("cannot create the heat map folder '" + output_dir() + "'");
    files_ = std::make_unique<OutputFiles>(output_dir(), "tactile_", size_t(keep_files()));
  }
  void sense() override {
    if (image.connected() && cycle() % uint64_t(image_every_n()) == 0) {
      TactilePads& t = image.begin_write();
      t.pads = pads(), t.rows = rows(), t.cols = cols();
      const size_t n = std::min(cells.size(), size_t(TactilePads::kMaxCells));
      for (size_t i = 0; i < n; ++i) t.cells[i] = uint16_t(std::clamp(cells[i], 0.0, 65535.0));
      image.commit();
    }
    const int n = every_n();
    if (simulated_clock() && n > 0 && cycle() % uint64_t(n) == 0) write("tactile_" + std::to_string(cycle()) + ".png");
  }
  void stop() override {
    write("tactile_last.png");
    if (files_) say_line("mca: " + path() + ": " + files_->summary());
  }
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
    if (ok) {
      if (files_) files_->wrote(file);
      return;
    }
    if (++failures_ == 1) {
      first_failure_ = "cannot write '" + fs::absolute(file).string() + "': " + why;
      say_line("mca: " + path() + " (tactile.HeatMap): " + first_failure_ + " (further failures are counted in the summary)");
    }
  }
  std::unique_ptr<OutputFiles> files_;  // the newest keep_files heat maps
  uint64_t writes_ = 0, failures_ = 0;
  std::string first_failure_;
};

}  // namespace mca::tactile

MCA_REGISTER_MODULE(mca::tactile::HeatMap, "tactile.HeatMap", "PNG heat maps of the tactile pads with their cell values (Fig. 6 a, b)")
