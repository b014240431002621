// The `image` blackboard type (image_board.cpp): cv::Mat boards, and which of them hold RGB
// rather than OpenCV's BGR (format rgb8), for the code that encodes or decodes their pixels.
#pragma once
#include "mca/blackboard.h"

namespace mca::vision {

// True for an image board declared with format rgb8 (3 channels in R, G, B order).
bool image_board_is_rgb(const BlackboardBase& board);

}  // namespace mca::vision
