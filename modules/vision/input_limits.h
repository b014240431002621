// Bounds on what the vision layer reads, so that no input file or value makes a part or a
// tool crash, block or allocate without limit (README, "Input limits"). The checks return
// a Status whose message the caller wraps into its own error type.
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "mca/status.h"

namespace mca::vision {

namespace limits {
constexpr int kMaxImageSide = 16384;                      // px, width or height of any image
constexpr double kMaxImagePixels = 64e6;                  // px per image (64 Mpx)
constexpr uintmax_t kMaxImageFileBytes = 512ull << 20;    // an image file
constexpr uintmax_t kMaxTextFileBytes = 16ull << 20;      // list, points, scene, frames, calibration files
constexpr size_t kMaxListEntries = 100000;                // files in a list or a numbered pattern
constexpr size_t kMaxPoints = 1000000;                    // points of a points file
constexpr int kMaxWindowPx = 51;                          // NCC window
}  // namespace limits

// `path` must exist, be a regular file (not a FIFO, device or directory: those could block
// or never end) and hold at most `max_bytes`. `what` names it in the message ("image",
// "file list", ...).
Status check_input_file(const std::string& path, uintmax_t max_bytes, const std::string& what);
// check_input_file, and the file must be text: no NUL bytes. For every text file that a
// parser reads whole (calibration files, image lists: vision/file_storage.h).
Status check_text_file(const std::string& path, uintmax_t max_bytes, const std::string& what);

// A file to write: ok when `path` does not exist or is a regular file; a FIFO would block
// the writer until someone reads, a directory or device cannot take the output.
Status check_output_file(const std::string& path, const std::string& what);

// Width and height from the file header (PNG, JPEG, BMP, PNM, GIF, WebP, TIFF), without
// decoding; false when the format is not one of these or the header is unreadable.
bool image_header_size(const std::string& path, cv::Size& size);

// Ok when `size` is within kMaxImageSide and kMaxImagePixels, else why not.
Status check_image_size(cv::Size size, const std::string& what);

// Reads an image with the checks above: the file first, then the header's size before
// decoding, then the decoded size. The image (never empty), or why there is none.
Result<cv::Mat> read_image(const std::string& path, int flags, const std::string& what = "image");

// A number given by a user: ok when finite and in [lo, hi], else "is not a number" /
// "is too large" / "must be in [lo, hi]".
Status check_number(double v, double lo, double hi);

}  // namespace mca::vision
