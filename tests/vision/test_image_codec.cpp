// The image board's channel codec (vision/image_board.cpp): a raw snapshot of an rgb8 board
// becomes a PNG in OpenCV's BGR order without the snapshot being written to. The snapshot is a
// ring slot the loop filled; converting it in place would corrupt what another reader of the
// same slot sees (a second encode, a second consumer thread: a race that ThreadSanitizer
// cannot see inside OpenCV, but that garbles the colours of every other encode).
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <string>
#include <thread>
#include <vector>

#include "mca/channels.h"
#include "mca/registry.h"

using namespace mca;

namespace {

struct Snapshot {
  std::unique_ptr<BlackboardBase> board;
  std::vector<unsigned char> raw;
  cv::Mat rgb;  // the pixels written, in R, G, B order
};

Snapshot rgb_snapshot() {
  Snapshot s;
  BlackboardOptions bo;
  bo.values["width"] = "40";
  bo.values["height"] = "30";
  bo.values["format"] = "rgb8";
  const BlackboardType* t = Registry::instance().find_blackboard("image");
  s.board = t->make("img", bo);
  s.board->allocate(1);
  auto& b = static_cast<Blackboard<cv::Mat>&>(*s.board);
  cv::Mat& m = b.begin_write();
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) m.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(10 + x), uchar(100 + y), uchar(200));
  s.rgb = m.clone();
  b.commit(TimePoint(1000));
  s.raw.resize(t->codec->snapshot_size(*s.board));
  const size_t n = t->codec->snapshot(*s.board, s.raw.data(), s.raw.size());
  EXPECT_EQ(n, s.raw.size());
  return s;
}

cv::Mat decode_png(const std::string& message) {
  const std::string key = "\"data\":\"";
  const size_t from = message.find(key) + key.size();
  std::string png;
  EXPECT_TRUE(base64_decode(message.substr(from, message.find('"', from) - from), png));
  return cv::imdecode(cv::Mat(1, int(png.size()), CV_8UC1, png.data()), cv::IMREAD_UNCHANGED);
}

const BoardCodec& image_codec() { return *Registry::instance().find_blackboard("image")->codec; }

}  // namespace

TEST(ImageCodec, AnRgbSnapshotIsEncodedInBgrOrderAndLeftAsItWas) {
  Snapshot s = rgb_snapshot();
  const std::vector<unsigned char> before = s.raw;
  std::string first, second;
  image_codec().encode(s.raw.data(), s.raw.size(), "img", 5, first);
  EXPECT_TRUE(s.raw == before) << "the encoder wrote to the snapshot";
  image_codec().encode(s.raw.data(), s.raw.size(), "img", 5, second);
  EXPECT_EQ(first, second) << "a second encode of the same snapshot differs";
  cv::Mat bgr = decode_png(first);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  ASSERT_EQ(bgr.size(), s.rgb.size());
  for (cv::Point p : {cv::Point(0, 0), cv::Point(39, 0), cv::Point(7, 29)}) {
    EXPECT_EQ(bgr.at<cv::Vec3b>(p)[2], s.rgb.at<cv::Vec3b>(p)[0]) << p;  // R is R
    EXPECT_EQ(bgr.at<cv::Vec3b>(p)[1], s.rgb.at<cv::Vec3b>(p)[1]) << p;
    EXPECT_EQ(bgr.at<cv::Vec3b>(p)[0], s.rgb.at<cv::Vec3b>(p)[2]) << p;
  }
}

// Two consumers (a live server and a recorder) encoding one snapshot at the same time: each
// gets the right image every time (an in-place conversion swaps the channels under the other).
TEST(ImageCodec, TwoThreadsEncodingOneSnapshotShareNothing) {
  Snapshot s = rgb_snapshot();
  std::string expected;
  image_codec().encode(s.raw.data(), s.raw.size(), "img", 5, expected);
  const unsigned char* raw = s.raw.data();
  const size_t n = s.raw.size();
  int wrong[2] = {0, 0};
  auto encode_many = [&](int who) {
    std::string out;
    for (int i = 0; i < 50; ++i) {
      out.clear();
      image_codec().encode(raw, n, "img", 5, out);
      wrong[who] += out != expected;
    }
  };
  std::thread a(encode_many, 0), b(encode_many, 1);
  a.join();
  b.join();
  EXPECT_EQ(wrong[0], 0);
  EXPECT_EQ(wrong[1], 0);
}

TEST(ImageCodec, ASnapshotShorterThanItsHeaderSaysIsRefused) {
  Snapshot s = rgb_snapshot();
  std::string out;
  EXPECT_THROW(image_codec().encode(s.raw.data(), s.raw.size() - 1, "img", 5, out), std::runtime_error);
  EXPECT_THROW(image_codec().encode(s.raw.data(), 10, "img", 5, out), std::runtime_error);
}
