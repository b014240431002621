// sdk_vision_part: a part executable outside the mcakit tree. sdk.Rectangle draws one
// bright rectangle into an image board, vision.ObjectFeatures (mcakit::vision) segments it,
// sdk.Report prints what it measured. This file names no symbol of libmcakit_vision: the
// vision types are there because the library is linked and so loaded at start.
#include <mca/part_main.h>
#include <mca/registry.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>

class Rectangle : public mca::Module {
 public:
  mca::BlackboardWriter<cv::Mat> image{this, "image", "grey image: black, one white rectangle"};
  mca::Parameter<int> u{this, "u", 100, mca::ParamInfo().min(0).unit("px").describe("left column")};
  mca::Parameter<int> v{this, "v", 50, mca::ParamInfo().min(0).unit("px").describe("top row")};
  mca::Parameter<int> w{this, "w", 40, mca::ParamInfo().min(1).unit("px")};
  mca::Parameter<int> h{this, "h", 30, mca::ParamInfo().min(1).unit("px")};
  void sense() override {
    cv::Mat& m = image.begin_write();
    m.setTo(cv::Scalar(0));
    cv::rectangle(m, cv::Rect(u(), v(), w(), h()), cv::Scalar(255), cv::FILLED);
    image.commit();
  }
};

class Report : public mca::Module {
 public:
  mca::SiElement found{this, "found", "", 0, "1 when an object was segmented"};
  mca::SiElement com_u{this, "com_u", "px", 0, "centre of mass"};
  mca::SiElement com_v{this, "com_v", "px"};
  mca::SiElement area{this, "area", "px"};
  void report(std::ostream& out) const override {
    out << path() << ": found " << found() << ", com " << com_u() << " " << com_v() << ", area " << area() << "\n";
  }
};

MCA_REGISTER_MODULE(Rectangle, "sdk.Rectangle", "one white rectangle on black")
MCA_REGISTER_MODULE(Report, "sdk.Report", "prints the object's features at the end")

int main(int argc, char** argv) {
  return mca::part_main(argc, argv, "sdk_vision_part", mca::beside_executable("part.yaml"));
}
