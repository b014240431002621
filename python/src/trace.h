// A recording of chosen elements, one row per cycle of their loop, for Python: the part's
// Observer ring is drained into growing columns in C++ (after every simulated cycle by a
// sim consumer, on the real clock whenever Python looks), never by a Python call per cycle.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "mca/part.h"

namespace mca::py {

struct TraceData {
  std::string loop;
  std::vector<std::string> paths;  // "hand.controller.so.grasp_error", one per column
  std::vector<std::string> names;  // "grasp_error" (the element's name)
  Observer* observer = nullptr;    // owned by the part
  std::vector<double> time;        // seconds of the cycle's scheduled time
  std::vector<double> cycle;
  std::vector<std::vector<double>> columns;
  bool detached = false;           // the part is gone: nothing more arrives
  void drain();
  // The column of `key`: a full path or an element name that names one column. Throws
  // std::out_of_range (KeyError) naming the columns.
  size_t column_of(const std::string& key) const;
  // Writes the rows as one MCAP channel /trace/<loop> of JSON messages (time, cycle, columns).
  void to_mcap(const std::string& file) const;
};

// The elements that `specs` name: "g.m.so.x", "g.m.so[a, b]" or a whole vector "g.m.so",
// each as one element path; all must belong to one loop (its name is returned in `loop`).
std::vector<std::string> expand_elements(const Part& part, const std::vector<std::string>& specs, std::string& loop);

// Starts recording `specs` on `part` (simulated clock: drained after every cycle).
std::shared_ptr<TraceData> record(Part& part, const std::vector<std::string>& specs, size_t capacity);

}  // namespace mca::py
