#include "control/waypoints.h"

#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "mca/registry.h"

namespace mca::control {

void Waypoints::configure() {
  list_.clear();
  std::stringstream ss(targets());
  std::string item;
  while (std::getline(ss, item, ',')) {
    item.erase(0, item.find_first_not_of(' '));
    char* end = nullptr;
    double v = std::strtod(item.c_str(), &end);
    while (end && *end == ' ') ++end;
    if (end == item.c_str() || (end && *end != '\0'))
      throw std::invalid_argument("parameter 'targets': '" + item + "' is not a number (\"" + targets() + "\")");
    list_.push_back(v);
  }
  if (list_.empty()) throw std::invalid_argument("parameter 'targets' lists no target");
}

void Waypoints::start() {
  index_ = 0;
  since_ = TimePoint(-1);
}

void Waypoints::sense() { index.set(double(index_)); }

void Waypoints::control() {
  if (since_ < TimePoint(0)) since_ = now();
  if (to_seconds(now() - since_) >= dwell() - 1e-12) {
    since_ = now();
    if (index_ + 1 < list_.size()) ++index_;
    else if (mode() == Mode::kLoop) index_ = 0;
  }
  target.set(list_[index_]);
}

}  // namespace mca::control

MCA_REGISTER_MODULE(mca::control::Waypoints, "control.Waypoints", "steps through a list of targets with a dwell time")
