// vision.ImageSource: images from a file list, a numbered pattern, a video file or a camera
// device (cv::VideoCapture), one per cycle, onto an image blackboard. Missing or unreadable
// inputs are configuration errors naming the file; at the end of a sequence the source
// stops (holds no new frames, ended = 1), loops, or holds the last frame (republished).
// Decoding a file or a video frame allocates and reads from disk: run a source in a loop
// of its own when the rest of the loop must stay real-time.
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "mca/config.h"
#include "mca/registry.h"
#include "vision/opencv_threads.h"
#include "vision/input_limits.h"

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
  Parameter<int> max_files{this, "max_files", int(limits::kMaxListEntries),
                           ParamInfo().min(1).describe("most files a list or a numbered pattern may name")};

  SoElement frames{this, "frame", "", 0, "frames published"};
  SoElement index{this, "index", "", 0, "position in the sequence"};
  SoElement ended{this, "ended", "", 0, "1 once a 'stop' sequence is over"};
  SoElement width{this, "width", "px"};
  SoElement height{this, "height", "px"};

  void configure() override {
    vision::run_opencv_on_calling_thread();
    const std::string src = source();
    if (src.empty()) throw ConfigError("parameter 'source' is empty; give files, a pattern, a video or camera:N");
    const Kind k = kind() == Kind::kAuto ? kind_of(src) : kind();
    kind_ = k;
    files_.clear();
    const size_t most = size_t(max_files());
    if (k == Kind::kFiles) list_files(src, most);
    else if (k == Kind::kPattern) list_pattern(src, most);
    else if (k == Kind::kVideo) open_video(src);
    else open_camera(src);
    if (!files_.empty()) {  // the first file must decode: catch unreadable files now
      if (Result<cv::Mat> m = read_image(files_[0], cv::IMREAD_UNCHANGED, "image file"); !m)
        throw ConfigError(m.message());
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
      Result<cv::Mat> read = read_image(files_[index_], grayscale() ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
      if (!read) throw std::runtime_error(read.message());
      frame = std::move(*read);
    } else {
      if (!cap_.read(frame) || frame.empty()) {
        if (!at_end()) return;
        if (!cap_.read(frame) || frame.empty()) throw std::runtime_error("the video gives no frame after rewinding");
      }
      Status size = check_image_size(frame.size(), "a frame of '" + source() + "'");
      if (!size) throw std::runtime_error(size.message());
      if (grayscale() && frame.channels() == 3) cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
    }
    index.set(double(index_));
    ++index_;
    last_ = frame;
    publish(frame);
  }

 private:
  // kind: auto, from the source's form.
  static Kind kind_of(const std::string& src) {
    Kind k;
    std::string ext = fs::path(src).extension().string();
    for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (src.rfind("camera:", 0) == 0) k = Kind::kCamera;
    else if (src.find('%') != std::string::npos) k = Kind::kPattern;
    else if (ext == ".avi" || ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".webm" || ext == ".mpg") k = Kind::kVideo;
    else k = Kind::kFiles;
    return k;
  }
  // files: a comma-separated list, or @LIST, a file with one name a line ('#' comments).
  void list_files(const std::string& src, size_t most) {
    if (src[0] == '@') {
      std::string list = source.resolve_path(src.substr(1));
      // a FIFO, a device (/dev/zero) or a huge file would block or never end: check first
      Status file = check_input_file(list, limits::kMaxTextFileBytes, "file list");
      const std::string& why = file.message();
      if (!file) throw ConfigError(why.find("does not exist") != std::string::npos ? "cannot read the file list '" + list + "': it does not exist" : why);
      std::ifstream in(list);
      if (!in) throw ConfigError("cannot read the file list '" + list + "'");
      std::string line;
      while (std::getline(in, line)) {
        line = trim(line);
        if (line.empty() || line[0] == '#') continue;
        if (files_.size() >= most)
          throw ConfigError("the file list '" + list + "' names more than max_files = " + std::to_string(most) + " files");
        fs::path p(line);
        files_.push_back(p.is_absolute() ? line : (fs::path(list).parent_path() / p).string());
      }
    } else {
      size_t start = 0;
      while (start <= src.size()) {
        size_t c = src.find(',', start);
        std::string item = trim(src.substr(start, c == std::string::npos ? std::string::npos : c - start));
        if (!item.empty()) files_.push_back(source.resolve_path(item));
        if (files_.size() > most) throw ConfigError("'source' names more than max_files = " + std::to_string(most) + " files");
        if (c == std::string::npos) break;
        start = c + 1;
      }
    }
    if (files_.empty()) throw ConfigError("the file list '" + src + "' names no file");
    for (const auto& f : files_) {
      if (Status file = check_input_file(f, limits::kMaxImageFileBytes, "image file"); !file)
        throw ConfigError(file.message());
    }
  }
  // pattern: the files of a printf pattern from index 'first' on, up to the first missing one.
  void list_pattern(const std::string& src, size_t most) {
    Pattern pat = parse_pattern(src);
    std::string previous;
    for (int i = first();; ++i) {
      std::string f = source.resolve_path(pat.name(i));
      if (f == previous) throw ConfigError("pattern '" + src + "' gives the same file name '" + f + "' for every index");
      previous = f;
      if (!fs::exists(f)) break;
      if (files_.size() >= most || i == std::numeric_limits<int>::max())
        throw ConfigError("pattern '" + src + "' matches more than max_files = " + std::to_string(most) + " files");
      if (Status file = check_input_file(f, limits::kMaxImageFileBytes, "image file"); !file)
        throw ConfigError(file.message());
      files_.push_back(f);
    }
    if (files_.empty())
      throw ConfigError("pattern '" + src + "': its first file '" + pat.name(first()) + "' does not exist");
  }
  void open_video(const std::string& src) {
    std::string f = source.resolve_path(src);
    if (!fs::exists(f)) throw ConfigError("video file '" + f + "' does not exist");
    Status file = check_input_file(f, UINTMAX_MAX, "video file");  // a FIFO would block the decoder
    if (!file) throw ConfigError(file.message());
    if (!cap_.open(f)) throw ConfigError("cannot open video '" + f + "' (no decoder for it?)");
  }
  void open_camera(const std::string& src) {
    std::string idx = src.rfind("camera:", 0) == 0 ? src.substr(7) : src;
    bool numeric = !idx.empty() && idx.find_first_not_of("0123456789") == std::string::npos;
    bool ok = numeric ? cap_.open(std::stoi(idx)) : cap_.open(idx);
    if (!ok) throw ConfigError("cannot open camera '" + idx + "'");
  }

  // A numbered pattern: literal text around exactly one integer conversion (%d, %02d, %5d,
  // %i; flags "-+ 0#" and a width up to 99); %% is a literal percent. Never passed to
  // printf as a whole: only the checked conversion is.
  struct Pattern {
    std::string prefix, conversion, suffix;
    std::string name(int i) const {
      char buf[128];
      std::snprintf(buf, sizeof buf, conversion.c_str(), i);
      return prefix + buf + suffix;
    }
  };
  static Pattern parse_pattern(const std::string& src) {
    Pattern p;
    bool have = false;
    auto bad = [&](const std::string& why) {
      return ConfigError("pattern '" + src + "': " + why +
                         "; a pattern takes exactly one integer conversion such as %d, %02d or %5d (%% for a literal percent)");
    };
    for (size_t i = 0; i < src.size(); ++i) {
      std::string& text = have ? p.suffix : p.prefix;
      if (src[i] != '%') {
        text += src[i];
        continue;
      }
      if (i + 1 < src.size() && src[i + 1] == '%') {
        text += '%';
        ++i;
        continue;
      }
      size_t j = i + 1;
      while (j < src.size() && std::string("-+ 0#").find(src[j]) != std::string::npos) ++j;
      size_t w = j;
      while (j < src.size() && std::isdigit(static_cast<unsigned char>(src[j]))) ++j;
      if (j - w > 2) throw bad("the width of '" + src.substr(i, j - i) + "' is too large (at most 99)");
      if (j >= src.size() || (src[j] != 'd' && src[j] != 'i'))
        throw bad("'" + src.substr(i, std::min(j + 1, src.size()) - i) + "' is not an integer conversion");
      if (have) throw bad("more than one conversion");
      have = true;
      p.conversion = src.substr(i, j + 1 - i);
      i = j;
    }
    if (!have) throw bad("no integer conversion");
    return p;
  }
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
