// Our FileStorage reader (vision/file_storage.h) against OpenCV's: what OpenCV writes
// (YAML, XML, JSON) and OpenCV's own sample files read to the same tree and values here as
// with cv::FileStorage (on well-formed files OpenCV's parser is a safe oracle); malformed
// files give a ConfigError at file:line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "mca/error.h"
#include "vision/file_storage.h"
#include "vision/stereo_rig.h"

namespace fs = std::filesystem;
using mca::vision::StorageNode;

namespace {

const fs::path kOpenCvData = "/usr/share/doc/opencv-doc/examples/data";

std::string temp(const std::string& name) {
  return (fs::temp_directory_path() / ("mca_fst_" + std::to_string(getpid()) + "_" + name)).string();
}

// Compares our tree with OpenCV's, naming the path of the first difference.
void expect_same(const cv::FileNode& cv_node, const StorageNode& ours, const std::string& path) {
  SCOPED_TRACE(path);
  if (cv_node.isMap()) {
    ASSERT_TRUE(ours.is_map()) << "OpenCV reads a map";
    std::vector<cv::String> keys = cv_node.keys();
    ASSERT_EQ(keys.size(), ours.items.size());
    for (size_t i = 0; i < keys.size(); ++i) {
      EXPECT_EQ(ours.items[i].first, keys[i]) << "keys in file order";
      const StorageNode* n = ours.find(keys[i]);
      ASSERT_NE(n, nullptr) << keys[i];
      expect_same(cv_node[keys[i]], *n, path + "." + keys[i]);
    }
  } else if (cv_node.isSeq()) {
    ASSERT_TRUE(ours.is_seq()) << "OpenCV reads a sequence of " << cv_node.size();
    ASSERT_EQ(size_t(cv_node.size()), ours.elements.size());
    size_t i = 0;  // iterate: cv::FileNode's operator[](int) walks from the start each time
    for (auto it = cv_node.begin(); it != cv_node.end(); ++it, ++i) expect_same(*it, ours.elements[i], path + "[" + std::to_string(i) + "]");
  } else if (cv_node.isInt() || cv_node.isReal()) {
    double v = 0;
    ASSERT_TRUE(ours.number(v)) << "OpenCV reads the number " << cv_node.real() << ", we read '" << ours.value << "'";
    if (std::isnan(cv_node.real())) EXPECT_TRUE(std::isnan(v));
    else EXPECT_EQ(v, cv_node.real());
  } else if (cv_node.isString()) {
    ASSERT_TRUE(ours.is_scalar());
    EXPECT_EQ(ours.value, cv_node.string());
  } else {
    FAIL() << "OpenCV node type " << cv_node.type();
  }
}

void expect_same_as_opencv(const std::string& file) {
  cv::FileStorage cvfs(file, cv::FileStorage::READ);
  ASSERT_TRUE(cvfs.isOpened()) << file;
  StorageNode ours = mca::vision::read_storage(file, "test file");
  expect_same(cvfs.root(), ours, file);
}

std::string error_of(const std::string& text, const std::string& name = "bad.yml") {
  std::string f = temp(name);
  std::ofstream(f) << text;
  try {
    mca::vision::read_storage(f, "test file");
    fs::remove(f);
    return "";
  } catch (const mca::ConfigError& e) {
    fs::remove(f);
    std::string m = e.what();
    // strip the temp path: "<path>:LINE..." -> ":LINE..."
    return m.rfind(f, 0) == 0 ? m.substr(f.size()) : m;
  }
}

}  // namespace

TEST(FileStorage, ReadsWhatOpenCvWritesInYamlXmlAndJson) {
  cv::Mat d = (cv::Mat_<double>(3, 3) << 800.25, 0, 319.5, 0, 801.125, 239.5, 0, 0, 1);
  cv::Mat f = (cv::Mat_<float>(1, 5) << 0.1f, -0.25f, 1e-3f, -2e-4f, 0.f);
  cv::Mat i = (cv::Mat_<int>(2, 2) << 1, -2, 3, 2147483647);
  cv::Mat one = (cv::Mat_<double>(1, 1) << -1e-300);
  for (const char* ext : {".yml", ".xml", ".json"}) {
    SCOPED_TRACE(ext);
    std::string file = temp(std::string("written") + ext);
    {
      cv::FileStorage w(file, cv::FileStorage::WRITE);
      w << "image_width" << 640 << "image_height" << 480 << "scale" << 0.125 << "name" << "left camera";
      w << "M1" << d << "D1" << f << "I" << i << "one" << one;
      w << "imagelist" << "[" << "left01.jpg" << "right01.jpg" << "with space.png" << "]";
      w << "nested" << "{" << "a" << 1 << "b" << "[" << 1.5 << "x" << "]" << "}";
    }
    expect_same_as_opencv(file);
    StorageNode root = mca::vision::read_storage(file, "test file");
    for (auto [key, m] : {std::pair<const char*, cv::Mat>{"M1", d}, {"D1", f}, {"I", i}, {"one", one}}) {
      ASSERT_NE(root.find(key), nullptr) << key;
      mca::vision::StorageMatrix s = mca::vision::read_storage_matrix(*root.find(key), file, key, 16);
      cv::Mat m64;
      m.convertTo(m64, CV_64F);
      ASSERT_EQ(s.rows, m.rows);
      ASSERT_EQ(s.cols, m.cols);
      for (int k = 0; k < int(m.total()); ++k) EXPECT_EQ(s.data[k], m64.ptr<double>()[k]) << key << "[" << k << "]";
    }
    fs::remove(file);
  }
}

TEST(FileStorage, ReadsOpenCvsOwnSampleFilesAsOpenCvDoes) {
  int n = 0;
  for (const char* name : {"intrinsics.yml", "left_intrinsics.yml", "calibration.yml", "stereo_calib.xml", "data01.xml", "H1to3p.xml"}) {
    fs::path p = kOpenCvData / name;
    ASSERT_TRUE(fs::exists(p)) << p << " (Debian package opencv-doc)";
    expect_same_as_opencv(p.string());
    ++n;
  }
  EXPECT_EQ(n, 6);
}

TEST(FileStorage, StereoRigSavedByOpenCvLoadsInEveryForm) {
  mca::vision::StereoRig rig = mca::vision::StereoRig::from_head({640, 480}, 800, {320, 240}, 0.09, 0.05);
  for (const char* ext : {".yml", ".xml", ".json"}) {
    std::string file = temp(std::string("rig") + ext);
    rig.save(file);
    mca::vision::StereoRig back = mca::vision::StereoRig::load(file);
    EXPECT_EQ(back.image_size, cv::Size(640, 480)) << ext;
    EXPECT_LT(cv::norm(back.F - rig.F), 1e-12) << ext;
    fs::remove(file);
  }
}

TEST(FileStorage, MalformedFilesAreLocatedErrors) {
  // YAML: lines count from the top, the %YAML:1.0 directive included
  EXPECT_EQ(error_of("%YAML:1.0\n---\na: 1\nb: [1, 2\n"), ":5: cannot parse test file: end of sequence flow not found");
  EXPECT_EQ(error_of("%YAML:1.0\na: 1\na: 2\n"), ":3: cannot parse test file: duplicate key 'a'");
  EXPECT_EQ(error_of("a: 1\n---\nb: 2\n"), ":2: cannot parse test file: text after the document (a second YAML document, or a stray character after it)");
  // yaml-cpp's LoadAll loops for ever on this one (fuzzing): it must end, with an error
  EXPECT_NE(error_of("{\"M1\":[0]},").find("cannot parse test file"), std::string::npos);
  // XML
  EXPECT_EQ(error_of("<?xml version=\"1.0\"?>\n<opencv_storage>\n<M1>1 2\n", "a.xml"),
            ":3: cannot parse test file: element <M1> is not closed (expected </M1>)");
  EXPECT_EQ(error_of("<?xml version=", "b.xml"), ":1: cannot parse test file: unterminated declaration '<?'");
  EXPECT_EQ(error_of("<opencv_storage>\n<a>1</b>\n</opencv_storage>\n", "c.xml"),
            ":2: cannot parse test file: </b> closes <a> (opened on line 2)");
  EXPECT_EQ(error_of("<opencv_storage><a>1</a>\n<a>2</a></opencv_storage>", "d.xml"),
            ":2: cannot parse test file: duplicate element <a> in <opencv_storage>");
  EXPECT_EQ(error_of("<opencv_storage><a>1 <b>2</b></a></opencv_storage>", "e.xml"),
            ":1: cannot parse test file: <a> mixes named elements with values or <_> items");
  EXPECT_EQ(error_of("<opencv_storage><a>&bogus;</a></opencv_storage>", "f.xml"), ":1: cannot parse test file: unknown entity '&bogus;'");
  EXPECT_EQ(error_of("<root/>", "g.xml"), ":1: cannot parse test file: the root element is <root>, expected <opencv_storage>");
  EXPECT_EQ(error_of("<opencv_storage></opencv_storage>trailing", "h.xml"),
            ":1: cannot parse test file: text after the closing </opencv_storage>");
  EXPECT_EQ(error_of("<opencv_storage><a>\"open</a></opencv_storage>", "i.xml"), ":1: cannot parse test file: unterminated quoted string");
  // entities decode
  EXPECT_EQ(error_of("<opencv_storage><a>\"x &lt;&amp;&#65;&#x42;\"</a></opencv_storage>", "j.xml"), "");
}

TEST(FileStorage, NestingAndSizeAreBounded) {
  std::string deep_xml = "<opencv_storage>", close;
  for (int i = 0; i < 100; ++i) deep_xml += "<a>", close = "</a>" + close;
  EXPECT_EQ(error_of(deep_xml + close + "</opencv_storage>", "deep.xml"), ":1: cannot parse test file: nested deeper than 64 levels");
  std::string deep_yaml = std::string(100, '[') + std::string(100, ']');
  std::string dm = error_of(deep_yaml);
  EXPECT_NE(dm.find("cannot parse test file: nested"), std::string::npos) << dm;
  // an alias bomb: 10 levels of 10 aliases each would be 1e10 nodes
  std::string bomb = "a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n";
  for (int i = 1; i <= 9; ++i) {
    bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) bomb += std::string(k ? ", " : "") + "*a" + std::to_string(i - 1);
    bomb += "]\n";
  }
  std::string m = error_of(bomb);
  EXPECT_NE(m.find("cannot parse test file: more than 2000000 values"), std::string::npos) << m;
}

TEST(FileStorage, MatricesAreCheckedAgainstTheirHeader) {
  auto matrix_error = [](const std::string& body) {
    std::string f = temp("m.yml");
    std::ofstream(f) << "%YAML:1.0\nM: !!opencv-matrix\n" << body;
    try {
      StorageNode root = mca::vision::read_storage(f, "test file");
      mca::vision::read_storage_matrix(*root.find("M"), f, "M", 16);
      fs::remove(f);
      return std::string();
    } catch (const mca::ConfigError& e) {
      fs::remove(f);
      std::string w = e.what();
      return w.substr(f.size());
    }
  };
  EXPECT_EQ(matrix_error("  rows: 2\n  cols: 1\n  dt: d\n  data: [1, 2]\n"), "");
  EXPECT_EQ(matrix_error("  rows: 2\n  cols: 1\n  dt: d\n  data: [1, 2, 3]\n"), ":6: calibration key 'M': data holds 3 values, rows x cols = 2");
  EXPECT_EQ(matrix_error("  rows: 17\n  cols: 1\n  dt: d\n  data: [1]\n"),
            ":2: calibration key 'M': not a calibration matrix (rows and cols must be whole numbers in 1..16)");
  EXPECT_EQ(matrix_error("  rows: 1\n  cols: 1\n  dt: 3d\n  data: [1, 2, 3]\n"),
            ":5: calibration key 'M': element type dt: '3d' is not one of u, c, w, s, i, f, d (one channel)");
  EXPECT_EQ(matrix_error("  rows: 1\n  cols: 2\n  dt: d\n  data: [1, x]\n"), ":6: calibration key 'M': data value 'x' is not a number");
  EXPECT_EQ(matrix_error("  rows: 1\n  cols: 1\n  dt: d\n  data: [\"1\"]\n"), ":6: calibration key 'M': data value '1' is not a number");
  EXPECT_EQ(matrix_error("  rows: 1\n  cols: 1\n  dt: d\n"), ":2: calibration key 'M': not a matrix (no 'data')");
}

TEST(FileStorage, NumbersAreWholeTokens) {
  auto num = [](const std::string& text, double& v) {
    StorageNode n;
    n.value = text;
    return n.number(v);
  };
  double v = 0;
  EXPECT_TRUE(num("1.", v) && v == 1.0);
  EXPECT_TRUE(num("+2.5e-3", v) && v == 2.5e-3);
  EXPECT_TRUE(num("-7", v) && v == -7);
  EXPECT_TRUE(num(".Inf", v) && std::isinf(v) && v > 0);
  EXPECT_TRUE(num("-.inf", v) && std::isinf(v) && v < 0);
  EXPECT_TRUE(num(".NaN", v) && std::isnan(v));
  for (const char* bad : {"", "1 2", "1x", "+-1", "++1", "0x10", "d", "1,5"}) EXPECT_FALSE(num(bad, v)) << "'" << bad << "'";
  StorageNode q;
  q.value = "3";
  q.quoted = true;
  EXPECT_FALSE(q.number(v)) << "a quoted value is a string";
  long long w = 0;
  q.quoted = false;
  EXPECT_TRUE(q.whole(1, 16, w) && w == 3);
  q.value = "3.5";
  EXPECT_FALSE(q.whole(1, 16, w));
  q.value = "1e300";
  EXPECT_FALSE(q.whole(1, 16, w));
}
