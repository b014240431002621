// StereoScene: a synthetic stereo head looking at planar objects (extruded polygons, convex
// or not) on a table: the mock sensor of the vision layer. A rig like the paper's MEGA-D
// head: 640x480 per camera, 4.8 mm lenses, 6.0 um pixel pitch (so f = 800 px), 9 cm
// baseline, the right camera turned by a small vergence angle about y (eq. 7).
//
// Images are ray-cast per pixel with s x s supersampling (anti-aliased edges), Lambertian
// shading, optional procedural texture, optional lens distortion (rays of the distorted
// pixels) and Gaussian noise. The scene is static, so the clean images are rendered once;
// each frame adds fresh noise without allocating. Ground truth (vertices, projections,
// ray intersections) is exposed for tests.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mca/status.h"
#include "vision/stereo_rig.h"

namespace mca::sim {

struct SceneObject {
  std::vector<cv::Point2d> polygon;  // outline in the object frame (m), either orientation
  double height = 0.02;              // extrusion (m)
  double x = 0, y = 0, yaw = 0;      // pose on the table (m, m, rad)
  double albedo = 0.85;
  double texture = 0.0;              // relative amplitude of the top face texture
};

struct HeadSpec {
  cv::Size size{640, 480};
  double focal_mm = 4.8;
  double pixel_um = 6.0;
  double baseline_m = 0.09;
  double vergence_deg = 3.0;   // the right camera turned toward the left one about y
  double distance_m = 0.7;     // left camera centre to the table point it looks at
  double elevation_deg = 55;   // viewing angle below the horizontal
  cv::Mat distortion;          // 1x5 (k1 k2 p1 p2 k3) for both cameras, or empty
};

struct SceneSpec {
  HeadSpec head;
  double table_albedo = 0.3;
  double table_texture = 0.25;
  // A repetitive table pattern: stripes across the table's x axis (the baseline's
  // direction, so along the epipolar lines), brightness 1 + table_stripes sin(2 pi x / period).
  double table_stripes = 0.0;
  double stripe_period_m = 0.012;
  cv::Vec3d light{0.3, -0.6, 1.0};  // towards the light, table frame
  double ambient = 0.35;
  double noise_sigma = 0.0;         // grey levels
  double blur_px = 0.0;             // defocus: Gaussian point spread (sigma, px); 0 = sharp
  int supersampling = 4;
  std::vector<SceneObject> objects;
  // Cameras from a calibration file instead of the head's nominal pinhole (the pose of the
  // head over the table still comes from `head`).
  bool use_rig = false;
  vision::StereoRig rig;

  // YAML scene file (see config/scenes/); throws mca::ConfigError with file and line.
  // Numbers must be finite and in sane ranges; sizes are bounded (check_size).
  static SceneSpec load(const std::string& path);
  // Limits of a scene: a side of at most kMaxSide px, at most kMaxRays rays per image
  // (width x height x supersampling^2), kMaxObjects objects of kMaxPolygonPoints points.
  static constexpr int kMaxSide = 4096;
  static constexpr double kMaxRays = 64e6;
  static constexpr size_t kMaxObjects = 100, kMaxPolygonPoints = 1000;
  // Ok when a head of this size can be rendered, else why not.
  static Status check_size(cv::Size size, int supersampling);
};

class StereoScene {
 public:
  explicit StereoScene(SceneSpec spec);
  const SceneSpec& spec() const { return spec_; }
  const vision::StereoRig& rig() const { return rig_; }
  const cv::Mat& clean_left() const { return clean_[0]; }
  const cv::Mat& clean_right() const { return clean_[1]; }
  void set_noise(double sigma) { spec_.noise_sigma = sigma; }

  // Clean images plus fresh noise into preallocated 8-bit images (no allocation when
  // `left`/`right` already have the size and type).
  void frame(cv::Mat& left, cv::Mat& right, uint64_t frame_index) const;

  // Ground truth, head (left camera) frame.
  std::vector<cv::Point3d> top_outline(size_t object) const;
  cv::Point3d centroid_top(size_t object) const;
  // Where the ray of an undistorted left pixel meets the plane of an object's top face.
  cv::Point3d on_top_plane(size_t object, cv::Point2d left_undistorted) const;
  // The 3-D outline point (top or bottom edge) whose image is this silhouette pixel of the
  // left image: where the pixel's ray passes closest to either outline.
  // `distance` (optional): how far (m, in the object's plane) that ray passes from the outline.
  cv::Point3d silhouette_point(size_t object, cv::Point2d left_undistorted, double* distance = nullptr) const;
  // Where the ray of an undistorted left pixel meets the table (z = 0).
  cv::Point3d on_table(cv::Point2d left_undistorted) const;
  cv::Matx33d table_to_head_rotation() const { return R_wl_; }
  cv::Vec3d table_to_head_translation() const { return t_wl_; }

 private:
  // What shade() needs of each object that is the same for every ray: the yaw's cosine and
  // sine, and each side face's edge start, edge, outward normal and length (faces of length 0
  // left out), in the order of the outline.
  struct Face {
    cv::Vec3d a, e, n;
    double len;
  };
  struct Prepared {
    double cs, sn;
    std::vector<Face> faces;
  };
  void prepare();
  // Renders camera `cam`'s clean image; its rows in blocks on up to hardware_concurrency()
  // threads (every pixel is computed alone, so the image is the same on any number).
  void render(int cam);
  void render_rows(int cam, int v0, int v1, cv::Mat& img) const;
  double shade(const cv::Vec3d& origin, const cv::Vec3d& dir) const;

  SceneSpec spec_;
  vision::StereoRig rig_;
  cv::Matx33d R_wl_;  // table -> left camera
  cv::Vec3d t_wl_;
  cv::Mat clean_[2];
  std::vector<float> noise_;
  std::vector<Prepared> prepared_;  // per object of spec_.objects
};

}  // namespace mca::sim
