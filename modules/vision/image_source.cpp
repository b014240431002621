// vision.ImageSource: images from a file list, a numbered pattern, a video file or a camera
// device (cv::VideoCapture), one per cycle, onto an image blackboard. Missing or unreadable
// inputs are configuration errors naming the file; at the end of a sequence the source
// stops (holds no new frames, ended = 1), loops, or holds the last frame (republished).
// Decoding a file or a video frame allocates and reads from disk: run a source in a loop
// of its own when the rest of the loop must stay real-time.
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mca/config.h"
#include "mca/registry.h"

namespace fs = std::filesystem;

namespace mca::vision {

class ImageSource : public Module {
 public:
  enum class Kind { kAuto, kFiles, kPattern, kVideo, kCamera };
  enum class End { kStop, kLoop, kHold };

  BlackboardWriter<cv::Mat> image{this, "image", "the current frame"};
  Parameter<std::string> source{this, "source", "", ParamInfo().file().describe(
      "'a.png, b.png' | '@list.txt' | 'dir/left%02d.jpg' | 'video.avi' | 'camera:0'")};
  EnumParameter<Kind> kind{this, "kind", Kind::kAuto,
                           {{"auto", Kind::kAuto}, {"files", Kind::kFiles}, {"pattern", Kind::kPattern},
                            {"video", Kind::kVideo}, {"camera", Kind::kCamera}},
                           ParamInfo().describe("how to read `source`; auto guesses from its form")};
  EnumParameter<End> end{this, "end", End::kLoop, {{"stop", End::kStop}, {"loop", End::kLoop}, {"hold", End::kHold}},
                         ParamInfo().describe("at the end of the sequence").runtime()};
  Parameter<int> first{this, "first", 1, ParamInfo().min(0).describe("first index of a numbered pattern")};
  Parameter<bool> grayscale{this, "grayscale", true, ParamInfo().describe("convert to 8-bit grey")};

  SoElement frames{this, "frame", "", 0, "frames published"};
  SoElement index{this, "index", "", 0, "position in the sequence"};
  SoElement ended{this, "ended", "", 0, "1 once a 'stop' sequence is over"};
  SoElement width{this, "width", "px"};
  SoElement height{this, "height", "px"};

  void configure() override {
    const std::string src = source();
    if (src.empty()) throw ConfigError("parameter 'source' is empty; give files, a pattern, a video or camera:N");
    Kind k = kind();
    if (k == Kind::kAuto) {
      std::string ext = fs::path(src).extension().string();
      for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
      if (src.rfind("camera:", 0) == 0) k = Kind::kCamera;
      else if (src.find('%') != std::string::npos) k = Kind::kPattern;
      else if (ext == ".avi" || ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".webm" || ext == ".mpg") k = Kind::kVideo;
      else k = Kind::kFiles;
    }
    kind_ = k;
    files_.clear();
    if (k == Kind::kFiles) {
      if (src[0] == '@') {
        std::string list = source.resolve_path(src.substr(1));
        std::ifstream in(list);
        if (!in) throw ConfigError("cannot read the file list '" + list + "'");
        std::string line;
        while (std::getline(in, line)) {
          line = trim(line);
          if (line.empty() || line[0] == '#') continue;
          fs::path p(line);
          files_.push_back(p.is_absolute() ? line : (fs::path(list).parent_path() / p).string());
        }
      } else {
        size_t start = 0;
        while (start <= src.size()) {
          size_t c = src.find(',', start);
          std::string item = trim(src.substr(start, c == std::string::npos ? std::string::npos : c - start));
          if (!item.empty()) files_.push_back(source.resolve_path(item));
          if (c == std::string::npos) break;
          start = c + 1;
        }
      }
      if (files_.empty()) throw ConfigError("the file list '" + src + "' names no file");
      for (const auto& f : files_)
        if (!fs::exists(f)) throw ConfigError("image file '" + f + "' does not exist");
    } else if (k == Kind::kPattern) {
      for (int i = first();; ++i) {
        char buf[4096];
        std::snprintf(buf, sizeof buf, src.c_str(), i);
        std::string f = source.resolve_path(buf);
        if (!fs::exists(f)) break;
        files_.push_back(f);
      }
      if (files_.empty()) {
        char buf[4096];
        std::snprintf(buf, sizeof buf, src.c_str(), first());
        throw ConfigError("pattern '" + src + "': its first file '" + std::string(buf) + "' does not exist");
      }
    } else if (k == Kind::kVideo) {
      std::string f = source.resolve_path(src);
      if (!fs::exists(f)) throw ConfigError("video file '" + f + "' does not exist");
      if (!cap_.open(f)) throw ConfigError("cannot open video '" + f + "' (no decoder for it?)");
    } else {
      std::string idx = src.rfind("camera:", 0) == 0 ? src.substr(7) : src;
      bool numeric = !idx.empty() && idx.find_first_not_of("0123456789") == std::string::npos;
      bool ok = numeric ? cap_.open(std::stoi(idx)) : cap_.open(idx);
      if (!ok) throw ConfigError("cannot open camera '" + idx + "'");
    }
    if (!files_.empty()) {  // the first file must decode: catch unreadable files now
      cv::Mat m = cv::imread(files_[0], cv::IMREAD_UNCHANGED);
      if (m.empty()) throw ConfigError("image file '" + files_[0] + "' cannot be read as an image");
    }
  }

  void start() override {
    index_ = 0;
    ended_ = false;
  }

  void sense() override {
    if (ended_) {
      if (end() == End::kHold && !last_.empty()) publish(last_);
      return;
    }
    cv::Mat frame;
    if (!files_.empty()) {
      if (index_ >= files_.size()) {
        if (!at_end()) return;
      }
      frame = cv::imread(files_[index_], grayscale() ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
      if (frame.empty()) throw std::runtime_error("cannot read image '" + files_[index_] + "'");
    } else {
      if (!cap_.read(frame) || frame.empty()) {
        if (!at_end()) return;
        if (!cap_.read(frame) || frame.empty()) throw std::runtime_error("the video gives no frame after rewinding");
      }
      if (grayscale() && frame.channels() == 3) cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
    }
    index.set(double(index_));
    ++index_;
    last_ = frame;
    publish(frame);
  }

 private:
  static std::string trim(std::string s) {
    size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  }
  // End of the sequence: returns true when there is a frame to read now (looped).
  bool at_end() {
    if (end() == End::kLoop) {
      index_ = 0;
      if (cap_.isOpened() && kind_ == Kind::kVideo) cap_.set(cv::CAP_PROP_POS_FRAMES, 0);
      return true;
    }
    ended_ = true;
    ended.set(1.0);
    if (end() == End::kHold && !last_.empty()) publish(last_);
    return false;
  }
  void publish(const cv::Mat& frame) {
    frame.copyTo(image.begin_write());  // no allocation once the slots have this size
    image.commit();
    frames.set(frames() + 1);
    width.set(frame.cols);
    height.set(frame.rows);
  }

  Kind kind_ = Kind::kFiles;
  std::vector<std::string> files_;
  cv::VideoCapture cap_;
  size_t index_ = 0;
  bool ended_ = false;
  cv::Mat last_;
};

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::ImageSource, "vision.ImageSource",
                    "images from file lists, numbered patterns, video files or cameras")
