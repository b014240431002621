#include "vision/opencv_threads.h"

#include <mutex>
#include <opencv2/core/utility.hpp>

namespace mca::vision {

void run_opencv_on_calling_thread() {
  static std::once_flag once;
  std::call_once(once, [] { cv::setNumThreads(0); });
}

}  // namespace mca::vision
