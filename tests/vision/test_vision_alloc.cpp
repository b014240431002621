// After the first frames, the vision loop (synthetic head, features on both images, grasp
// planning, stereo matching) allocates nothing per cycle on its thread. (OpenCV may run
// cv::threshold on its own worker threads; those are not the loop's and are not counted.)
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <string>
#include <vector>
#include <cstdlib>
#include <new>

#include "support/source_path.h"
#include "mca/config.h"
#include "support/alloc_counter.h"
#include "sim/stereo_scene.h"
#include "vision/features.h"
#include "vision/stereo_matcher.h"
#include <opencv2/imgproc.hpp>

using namespace mca;

TEST(VisionAllocation, SteadyStateCyclesAllocateNothing) {
  for (const char* mode : {"contour", "window"}) {
    LoadOptions o;
    o.sets = {"vision.matcher.mode=" + std::string(mode), "vision.overlay.every_n=0"};
    auto part = load_part(mca::test::source_path("config/stereo_grasp.yaml"), o);
    part->use_sim_clock(true);
    part->start();
    part->run_for(std::chrono::milliseconds(330));  // warm-up: buffers reach their sizes
    test::start_counting_allocations();
    part->run_for(std::chrono::seconds(2));  // 61 cycles, on this thread (simulated clock)
    uint64_t during = test::stop_counting_allocations();
    part->stop();
    EXPECT_EQ(during, 0u) << mode << " mode: heap allocations in 61 vision cycles";
    if (std::string(mode) == "contour") {
      EXPECT_EQ(part->get("vision.matcher").so()[0], 2.0) << mode;
    } else {
      // window mode on these contour points: the object's other edges along L_r score
      // within the uniqueness margin, so they are rejected as ambiguous; the
      // matcher still ran on every frame's grasp
      EXPECT_GE(part->get("vision.matcher").so()[2], 60.0) << mode << ": frames matched";
    }
  }
}

// Window matching itself: after one call, no path allocates, including those taken for the
// first time while counting (the first left-right check, a rejection of every kind).
TEST(VisionAllocation, WindowMatchingAllocatesOnNoPath) {
  sim::SceneSpec spec;
  spec.table_texture = 0.6;
  spec.table_stripes = 0.4;  // repetitive: ambiguous matches
  spec.supersampling = 1;
  sim::SceneObject box;
  box.polygon = {{-0.04, -0.03}, {0.04, -0.03}, {0.04, 0.03}, {-0.04, 0.03}};
  box.texture = 0;  // a flat top: no texture in the clean images
  spec.objects.push_back(box);
  sim::StereoScene scene(spec);
  scene.set_noise(3);
  cv::Mat L, R;
  scene.frame(L, R, 1);
  vision::StereoMatcher m;
  m.set_rig(scene.rig());
  vision::MatchParams near, far;
  far.zmin = 20;
  far.zmax = 30;
  const cv::Point2d centre = scene.rig().project_left(scene.centroid_top(0));
  (void)m.match_window(L, R, {2, 2}, near);  // the first call: rejected at once
  std::map<std::string, int> seen;
  std::vector<std::pair<vision::MatchStatus, bool>> results;
  results.reserve(4000);
  test::start_counting_allocations();
  for (int v = 0; v < 480; v += 16)
    for (int u = 0; u < 640; u += 16) {
      const cv::Point2d q(u, v);
      for (const vision::MatchParams* p : {&near, &far}) {
        vision::PointMatch a = m.match_window(L, R, q, *p);
        results.emplace_back(a.status, a.accepted);
      }
    }
  vision::PointMatch flat = m.match_window(scene.clean_left(), scene.clean_right(), centre, near);
  results.emplace_back(flat.status, flat.accepted);
  uint64_t during = test::stop_counting_allocations();
  for (const auto& r : results) ++seen[vision::reason(r.first)];
  EXPECT_EQ(during, 0u) << "heap allocations in " << results.size() << " window matches";
  for (const char* reason : {"ok", "ambiguous", "left-right", "outside image", "outside range", "no texture"})
    EXPECT_GT(seen[reason], 0) << reason << " never happened: the path was not exercised";
}

// The feature extractor after one image: an object whose polygon has ten times the vertices
// of the first one (a 40-gon after a quadrilateral) allocates nothing. The robot part's
// vision loop once allocated there under load: the sub-pixel edge lines grew with the
// polygon (found by MCA_ALLOC_TRACE=1 under ThreadSanitizer).
TEST(VisionAllocation, FeaturesOfAnObjectWithMoreVerticesAllocateNothing) {
  auto image_of = [](int sides) {
    cv::Mat img(480, 640, CV_8UC1, cv::Scalar(40));
    std::vector<cv::Point> poly;
    for (int i = 0; i < sides; ++i) {
      const double a = 2 * CV_PI * i / sides + 0.1;
      const double r = sides > 4 ? 150 + 25 * (i % 2) : 120;  // a star-like 40-gon: every vertex kept
      poly.emplace_back(int(320 + r * std::cos(a)), int(240 + r * std::sin(a)));
    }
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(220));
    return img;
  };
  const cv::Mat first = image_of(4), many = image_of(40);
  vision::FeatureExtractor fx;
  vision::ObjectFeatures f;
  f.reserve(16384, 512);  // as the vision part's feature board does
  vision::FeatureParams p;
  ASSERT_TRUE(fx.extract(first, p, f));
  const size_t first_vertices = f.polygon.size();
  test::start_counting_allocations();
  const bool found = fx.extract(many, p, f);
  const uint64_t during = test::stop_counting_allocations();
  ASSERT_TRUE(found);
  EXPECT_GE(f.polygon.size(), 4 * first_vertices) << "the second object must have many more vertices";
  EXPECT_EQ(during, 0u) << "allocations extracting " << f.polygon.size() << " vertices after " << first_vertices;
}
