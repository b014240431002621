// The epipolar band of window matching against a calibration error across the epipolar
// lines, on the synthetic scene with the renderer's truth.
#include <gtest/gtest.h>

#include <iostream>

#include "matcher_scenes.h"

using namespace mca;
using namespace mca::vision;
using namespace mca::test;

TEST(WindowMatching, TheEpipolarBandFollowsACalibrationErrorAcrossTheLine) {
  // the right camera's principal point believed `off` px lower than it is: every true right
  // point lies about that far from its line L_r. On L_r only (band 0) no match can come
  // within 1 px of the truth. With the band (2 px by default) a match whose peak lies within
  // it leaves L_r for the true point, and d_r measures the calibration's error; a peak
  // beyond the band is a deviation. (The band refines the peak of the line search; it does
  // not search the band, so the line search's gross mismatches on so fine a texture remain.)
  sim::SceneSpec s = scene_spec(20, false);
  s.table_texture = 1.0;
  s.supersampling = 2;
  sim::StereoScene scene(s);
  const cv::Mat& L = scene.clean_left();
  const cv::Mat& R = scene.clean_right();
  for (double off : {1.5, 3.5}) {
    StereoRig bad = scene.rig();
    bad.M2(1, 2) += off;
    bad.derive();
    MatchParams band, line;
    line.band_px = 0;
    TableFigures fb = match_table(scene, L, R, band, &bad), fl = match_table(scene, L, R, line, &bad);
    std::cout << "[ figures  ] calibration " << off << " px off across L_r, band " << band.band_px << " px: " << fb.text()
              << " mean d_r within 1 px " << fb.d_r_within << " px\n[ figures  ] the same, on L_r only: " << fl.text() << "\n";
    EXPECT_GE(fb.points, 300);
    EXPECT_EQ(fl.within, 0) << fl.text();
    EXPECT_EQ(fl.reasons["deviation above t"], 0) << fl.text();
    if (off < band.band_px) {
      EXPECT_GE(fb.within, 30) << fb.text();
      EXPECT_GE(fb.within, fb.accepted / 4) << fb.text();
      EXPECT_NEAR(fb.d_r_within, off, 0.35) << "d_r measures the calibration's error: " << fb.text();
    } else {
      EXPECT_EQ(fb.within, 0) << fb.text();
      EXPECT_GE(fb.reasons["deviation above t"], 50) << "peaks beyond the band: " << fb.text();
    }
  }
}
