// Visual features of one object in one image (paper section 2.1, eq. 1):
//   V = {glist, gparam, com}
// Segmentation to the object's bounding box, the object's contour, and grasp regions g_i:
// straight stretches of the contour with their end points, outward normal, length and
// orientation phi of the region relative to the centre of mass com.
//
// The extractor is our own code (threshold, connected components, Moore boundary tracing,
// Douglas-Peucker, sub-pixel edge refinement) so that after the first frame of a given size
// it allocates nothing: every buffer is kept.
#pragma once
#include <opencv2/core.hpp>
#include <vector>

namespace mca::vision {

struct GraspRegion {
  cv::Point2d p0, p1;   // end points (g_u_i, g_v_i+1), image pixels
  cv::Point2d mid;
  cv::Point2d normal;   // outward unit normal
  double length = 0;    // px
  double phi = 0;       // orientation of (mid - com), rad, atan2 in image coordinates
};

struct ObjectFeatures {
  bool found = false;
  uint64_t frame = 0;          // sequence number of the image it came from
  cv::Rect bbox;               // segmentation result
  double area = 0;             // px
  cv::Point2d com;             // centre of mass of the segmented region
  int threshold = 0;           // the grey level used
  std::vector<cv::Point> contour;      // boundary pixels, in tracing order
  std::vector<cv::Point2d> polygon;    // sub-pixel vertices, counter-clockwise in (u, v)
  std::vector<GraspRegion> regions;    // glist with gparam: one per polygon edge >= min length
  void reserve(size_t contour_points, size_t vertices);
  void clear();
};

struct FeatureParams {
  int grey_threshold = 0;     // grey levels; 0: Otsu's threshold of each image
  bool dark_object = false;   // the object is darker than the background
  double min_area_px = 400;
  double epsilon_px = 1.5;    // Douglas-Peucker tolerance
  double min_region_px = 10;  // shorter polygon edges are not grasp regions
  bool refine = true;         // sub-pixel edge lines from the grey levels
};

class FeatureExtractor {
 public:
  // Fills `out` from an 8-bit grey image. Returns out.found.
  bool extract(const cv::Mat& gray, const FeatureParams& p, ObjectFeatures& out);

 private:
  // the steps of extract(), in order; each but the last returns false when there is no object
  bool segment(const cv::Mat& gray, int thr, const FeatureParams& p, ObjectFeatures& out);
  bool trace_boundary(ObjectFeatures& out);
  bool make_polygon(double epsilon_px, ObjectFeatures& out);
  void refine_edges(const cv::Mat& gray, bool dark_object, ObjectFeatures& out);

  int otsu(const cv::Mat& gray);
  void simplify(const std::vector<cv::Point>& c, double eps, std::vector<int>& keep);
  cv::Mat binary_, mask_;
  std::vector<int> stack_, keep_, dp_stack_;
  std::vector<char> marks_;
  std::vector<cv::Vec3d> lines_;
};

// Regions, com and area of an exact polygon (vertices in pixels), for tests and tools.
ObjectFeatures features_from_polygon(const std::vector<cv::Point2d>& polygon, double min_region_px = 0);

double polygon_area(const std::vector<cv::Point2d>& p);  // signed (shoelace)
bool point_in_polygon(const std::vector<cv::Point2d>& p, cv::Point2d q);

}  // namespace mca::vision
