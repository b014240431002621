// Two modules that share a range scan through a blackboard instead of data vectors:
//
//   example.RangeScanner     writes the scan: one range per beam, all around (a simulated
//                            1-D laser scanner in a round room with one round obstacle)
//   example.NearestObstacle  reads the newest scan: the shortest range and its direction
//
// Data vectors suit a few named values that edges copy every cycle; a blackboard suits
// large data (scans, images): it is written in place and read without a copy.
#include <algorithm>
#include <cmath>
#include <ostream>
#include <vector>

#include "mca/registry.h"

namespace example {

constexpr double kPi = 3.14159265358979323846;

class RangeScanner : public mca::Module {
 public:
  // A port on the blackboard the config binds to it (by default the board named like the
  // port, `scan`). Its type, std::vector<double>, is that of the built-in `doubles` board.
  mca::BlackboardWriter<std::vector<double>> scan{this, "scan", "ranges in m, beam i at 360 i / n deg"};

  mca::Parameter<double> room_radius{this, "room_radius", 4.0, mca::ParamInfo().min(0).unit("m")};
  mca::Parameter<double> distance{this, "distance", 1.5, mca::ParamInfo().min(0).unit("m").describe("obstacle centre")};
  mca::Parameter<double> radius{this, "radius", 0.25, mca::ParamInfo().min(0).unit("m").describe("obstacle radius")};
  mca::Parameter<double> speed{this, "speed", 20, mca::ParamInfo().unit("deg/s").describe("obstacle circles the scanner").runtime()};

  void sense() override {
    // begin_write() hands out a buffer the framework allocated when the part was built
    // (360 values: the board's `size`); filling it allocates nothing.
    std::vector<double>& ranges = scan.begin_write();
    const double obstacle = speed() * mca::to_seconds(now()) * kPi / 180;  // its direction, rad
    for (size_t i = 0; i < ranges.size(); ++i) {
      const double off = 2 * kPi * double(i) / double(ranges.size()) - obstacle;
      const double along = distance() * std::cos(off), across = distance() * std::sin(off);
      const bool hit = along > 0 && std::fabs(across) < radius();  // the beam meets the obstacle
      ranges[i] = hit ? std::min(room_radius(), along - std::sqrt(radius() * radius() - across * across))
                      : room_radius();
    }
    scan.commit();  // publishes this version, stamped with the cycle's time
  }
};

class NearestObstacle : public mca::Module {
 public:
  mca::BlackboardReader<std::vector<double>> scan{this, "scan", "range scan"};
  mca::SoElement range{this, "range", "m", 0.0, "shortest range of the newest scan"};
  mca::SoElement angle{this, "angle", "deg", 0.0, "direction of that beam"};
  mca::SoElement sequence{this, "sequence", "", 0.0, "version of the scan used (1, 2, ...)"};

  void sense() override {
    // read() pins the newest complete version: the writer cannot overwrite it while `s`
    // lives, and nothing is copied. It is empty until the first commit().
    const mca::BlackboardRead<std::vector<double>> s = scan.read();
    if (!s) return;
    const std::vector<double>& r = *s;
    size_t best = 0;
    for (size_t i = 1; i < r.size(); ++i)
      if (r[i] < r[best]) best = i;
    range.set(r[best]);
    angle.set(360.0 * double(best) / double(r.size()));
    sequence.set(double(s.sequence()));
    age_ = mca::to_seconds(now() - s.timestamp());
  }

  void report(std::ostream& os) const override {
    os << path() << ": nearest obstacle " << range() << " m at " << angle() << " deg (scan " << sequence()
       << ", " << age_ * 1000 << " ms old)\n";
  }

 private:
  double age_ = 0;  // how old the scan was when read; 0: written in the same cycle
};

}  // namespace example

MCA_REGISTER_MODULE(example::RangeScanner, "example.RangeScanner", "simulated 1-D range scan onto a doubles blackboard")
MCA_REGISTER_MODULE(example::NearestObstacle, "example.NearestObstacle", "shortest range and its direction from a scan")
