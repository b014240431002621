// Helpers of the camera tests: a part with one vision.Camera from a config written for the
// test, SO reads by name, and stepping the simulated loop in step with the real time that the
// capture threads run in, until a condition holds (with a bound).
#pragma once
#include <chrono>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "mca/config.h"
#include "mca/part.h"

namespace mca::test {
inline std::ofstream file_out(const std::string& f) { return std::ofstream(f, std::ios::app); }
// A built part (simulated clock) from the config text `yaml`.
inline std::unique_ptr<Part> part_from_text(const std::string& name, const std::string& yaml) {
  const std::string file = ::testing::TempDir() + "/" + name + ".yaml";
  std::ofstream(file) << yaml;
  auto part = load_part(file);
  part->use_sim_clock(true);
  part->build();
  return part;
}

// A part with one camera writing `board` (an image board of w x h `format`), from a config
// file written for the test; `params` are extra lines of the camera's params.
inline std::unique_ptr<Part> camera_part(const std::string& name, const std::string& source, int w, int h, const std::string& format,
                                  const std::string& params = "") {
  const std::string file = ::testing::TempDir() + "/" + name + ".yaml";
  std::ofstream(file) << "part: " << name << "\nloops:\n  vision: {period: 10ms}\nblackboards:\n  img: {type: image, width: " << w
                      << ", height: " << h << ", format: " << format
                      << "}\ngroups:\n  vision:\n    loop: vision\n    modules:\n      cam:\n        type: vision.Camera\n"
                         "        blackboards: {image: img}\n        params:\n          source: \""
                      << source << "\"\n" << params;
  if (params.find("backoff_ms:") == std::string::npos) file_out(file) << "          backoff_ms: 20\n          max_backoff_ms: 100\n";
  auto part = load_part(file);
  part->use_sim_clock(true);
  part->build();
  return part;
}

inline double so(const Part& p, const std::string& module, const std::string& name) {
  const Module& m = p.get(module);
  auto i = m.so().find(name);
  if (!i) throw std::runtime_error("no SO element " + name);
  return m.so()[*i];
}

// Steps the loop in step with real time until `pred` holds or `ms` have passed.
template <class P>
bool run_until(Part& part, P pred, int ms = 10000) {
  if (!part.running()) part.start();
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the capture threads' pace, not a wait for an event
    part.run_for(std::chrono::milliseconds(10));
    if (pred()) return true;
  }
  return pred();
}
}  // namespace mca::test
