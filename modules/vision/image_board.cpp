// The `image` blackboard type (cv::Mat, preallocated to the configured size and format),
// registered by the vision module library: the framework itself knows no OpenCV.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>

#include "mca/channels.h"
#include "mca/registry.h"
#include "vision/image_board.h"

namespace mca {
namespace {

// An image board that knows whether its 3 channels are RGB (format rgb8) or BGR.
class ImageBoard : public Blackboard<cv::Mat> {
 public:
  ImageBoard(std::string name, std::function<void(cv::Mat&)> prototype, bool rgb, int rows, int cols, int type)
      : Blackboard<cv::Mat>(std::move(name), std::move(prototype)), rgb_(rgb), rows_(rows), cols_(cols), type_(type) {}
  bool rgb() const { return rgb_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int cv_type() const { return type_; }  // OpenCV type of the configured format

 private:
  bool rgb_;
  int rows_, cols_, type_;
};

constexpr size_t kMaxImageBytes = size_t(64) << 20;  // one image (each slot holds one)
constexpr int kMaxSide = 16384;                      // pixels, width and height

int image_format(const std::string& f, const BlackboardOptions& o) {
  if (f == "gray8") return CV_8UC1;
  if (f == "bgr8" || f == "rgb8") return CV_8UC3;
  if (f == "gray16") return CV_16UC1;
  if (f == "float32") return CV_32FC1;
  auto w = o.where.count("format") ? o.where.at("format") : o.board_where;
  throw ConfigError(w, "unknown image format '" + f + "'; known: gray8, bgr8, rgb8, gray16, float32");
}

std::unique_ptr<BlackboardBase> make_image(const std::string& name, BlackboardOptions& o) {
  const double w = o.take_number("width", 640), h = o.take_number("height", 480);
  const std::string f = o.take("format", "bgr8");
  o.reject_unknown(name, {"type", "width", "height", "format"});
  // Compared as doubles before any conversion: NaN or 1e30 never becomes an int.
  if (!(w >= 1) || !(h >= 1) || w > kMaxSide || h > kMaxSide || w != std::floor(w) || h != std::floor(h))
    throw ConfigError(o.board_where, "image blackboard '" + name + "' needs integer width and height in 1..16384");
  const int type = image_format(f, o);
  const double bytes = w * h * double(CV_ELEM_SIZE(type));
  if (bytes > double(kMaxImageBytes))
    throw ConfigError(o.board_where, "image blackboard '" + name + "' is too large: " + std::to_string(int(w)) + "x" +
                                         std::to_string(int(h)) + " " + f + " needs " +
                                         std::to_string((long long)(bytes) >> 20) + " MiB a slot; at most " +
                                         std::to_string(kMaxImageBytes >> 20) + " MiB");
  return std::make_unique<ImageBoard>(name, [=](cv::Mat& m) { m.create(int(h), int(w), type); m = 0; }, f == "rgb8", int(h),
                                      int(w), type);
}

// As a channel: foxglove.CompressedImage with a PNG (lossless, so that a replayed image is the
// recorded one bit for bit). A raw snapshot is a 16-byte header (rows, cols, OpenCV type,
// 1 for RGB order else 0, as int32) and the pixels row by row; the PNG is made off the loop.
constexpr size_t kRawHeader = 16;

size_t image_snapshot_size(const BlackboardBase& b) {
  size_t most = 0;
  const_cast<Blackboard<cv::Mat>&>(static_cast<const Blackboard<cv::Mat>&>(b)).for_each_buffer(
      [&](cv::Mat& m) { most = std::max(most, m.total() * m.elemSize()); });
  return kRawHeader + most;
}

size_t image_snapshot(const BlackboardBase& b, unsigned char* out, size_t cap) {
  auto r = static_cast<const Blackboard<cv::Mat>&>(b).read();
  if (!r) return 0;
  const cv::Mat& m = *r;
  const size_t row = m.cols * m.elemSize(), n = kRawHeader + row * size_t(m.rows);
  if (m.dims != 2 || n > cap) return 0;
  const int32_t hdr[4] = {m.rows, m.cols, m.type(), vision::image_board_is_rgb(b) ? 1 : 0};
  std::memcpy(out, hdr, kRawHeader);
  for (int y = 0; y < m.rows; ++y) std::memcpy(out + kRawHeader + row * size_t(y), m.ptr(y), row);
  return n;
}

// The header of the board's snapshots, from its configuration: what a subscription accepts.
size_t image_layout(const BlackboardBase& b, unsigned char* out, size_t cap) {
  const auto* board = dynamic_cast<const ImageBoard*>(&b);
  if (!board || cap < kRawHeader) return 0;
  const int32_t hdr[4] = {board->rows(), board->cols(), board->cv_type(), board->rgb() ? 1 : 0};
  std::memcpy(out, hdr, kRawHeader);
  return kRawHeader;
}

// The inverse of image_snapshot, into the writer's preallocated buffer (same size and type: a
// copy of the rows, no allocation).
bool image_restore(BlackboardBase& b, const unsigned char* raw, size_t n, TimePoint stamp) {
  if (n < kRawHeader) return false;
  int32_t hdr[4];
  std::memcpy(hdr, raw, kRawHeader);
  auto& board = static_cast<Blackboard<cv::Mat>&>(b);
  cv::Mat& m = board.begin_write();
  const size_t row = size_t(m.cols) * m.elemSize();
  if (m.dims != 2 || hdr[0] != m.rows || hdr[1] != m.cols || hdr[2] != m.type() ||
      (hdr[3] == 1) != vision::image_board_is_rgb(b) || n != kRawHeader + row * size_t(m.rows))
    return false;
  for (int y = 0; y < m.rows; ++y) std::memcpy(m.ptr(y), raw + kRawHeader + row * size_t(y), row);
  board.commit(stamp);
  return true;
}

// Runs on the consumer's thread (the live server's, the recorder's), on a ring slot the loop
// filled: the slot is only read. An rgb8 image is converted into this thread's own buffer,
// which keeps its pixels between calls (no allocation once it has the image's size); two
// consumers encoding the same snapshot at once share nothing.
void image_encode(const unsigned char* raw, size_t n, const std::string& frame_id, uint64_t stamp, std::string& out) {
  int32_t hdr[4];
  if (n < kRawHeader) throw std::runtime_error("image snapshot too short");
  std::memcpy(hdr, raw, kRawHeader);
  if (hdr[0] < 1 || hdr[1] < 1 || hdr[0] > kMaxSide || hdr[1] > kMaxSide || (hdr[2] & ~CV_MAT_TYPE_MASK) != 0 ||
      n < kRawHeader + size_t(hdr[0]) * size_t(hdr[1]) * size_t(CV_ELEM_SIZE(hdr[2])))
    throw std::runtime_error("image snapshot of " + std::to_string(n) + " bytes is shorter than its header says");
  // a header on the slot's pixels; cv::Mat has no read-only form, nothing below writes to it
  const cv::Mat m(hdr[0], hdr[1], hdr[2], const_cast<unsigned char*>(raw + kRawHeader));
  if (m.type() == CV_32FC1) throw std::runtime_error("float32 images have no PNG form");
  thread_local cv::Mat converted;
  const cv::Mat* bgr = &m;  // PNG encoding takes OpenCV's BGR order
  if (hdr[3] == 1 && m.channels() == 3) {
    cv::cvtColor(m, converted, cv::COLOR_RGB2BGR);
    bgr = &converted;
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", *bgr, png, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw std::runtime_error("PNG encoding failed");
  out += "{\"timestamp\":{\"sec\":";
  out += std::to_string(stamp / 1000000000ULL);
  out += ",\"nsec\":";
  out += std::to_string(stamp % 1000000000ULL);
  out += "},\"frame_id\":";
  append_json_string(out, frame_id);
  out += ",\"data\":\"";
  out += base64_encode(png.data(), png.size());
  out += "\",\"format\":\"png\"}";
}

std::shared_ptr<const BoardCodec> image_codec() {
  auto c = std::make_shared<BoardCodec>();
  c->schema_name = "foxglove.CompressedImage";
  c->schema_encoding = "jsonschema";
  c->schema = compressed_image_schema();
  c->snapshot_size = &image_snapshot_size;
  c->snapshot = &image_snapshot;
  c->encode = &image_encode;
  c->layout = &image_layout;
  c->restore = &image_restore;
  return c;
}

const detail::BlackboardRegistrar image_reg(BlackboardType{
    "image", "cv::Mat image; options: width, height (pixels), format (gray8, bgr8, rgb8, gray16, float32)",
    std::type_index(typeid(cv::Mat)), &make_image, image_codec()});
}  // namespace

bool vision::image_board_is_rgb(const BlackboardBase& board) {
  const auto* b = dynamic_cast<const ImageBoard*>(&board);
  return b && b->rgb();
}

}  // namespace mca
