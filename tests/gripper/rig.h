// A hand loop with gripper.Wsg50 against a simulator, for the driver's tests: the loop runs
// on the simulated clock in the test's thread (the test reads the module's vectors there),
// the driver's I/O thread and the simulator in real time.
#pragma once
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "mca/part.h"
#include "mca/registry.h"

namespace mca::test {

struct GripperRig {
  Part part{"t"};
  Module* drv;
  explicit GripperRig(const std::string& address, std::vector<std::string> sets = {}) {
    part.add_loop("hand", LoopConfig{std::chrono::milliseconds(5)});
    Group& g = part.add_group("hand", "hand");
    drv = &g.add("gripper", Registry::instance().find_module("gripper.Wsg50")->make(), "gripper.Wsg50");
    part.set_initial_parameter("hand.gripper.address", address);
    part.set_initial_parameter("hand.gripper.timeout_ms", "200");
    part.set_initial_parameter("hand.gripper.backoff_ms", "20");
    part.set_initial_parameter("hand.gripper.max_backoff_ms", "200");
    for (const auto& kv : sets) part.set_initial_parameter("hand.gripper." + kv.substr(0, kv.find('=')), kv.substr(kv.find('=') + 1));
    part.use_sim_clock(true);
    part.build();
  }
  double so(const std::string& name) const { return drv->so()[*drv->so().find(name)]; }
  void ci(const std::string& name, double v) { drv->ci().set(*drv->ci().find(name), v); }
  // Runs the loop in step with the real clock until `pred` holds or `ms` have passed.
  template <class P>
  // Steps of 5 ms (each at least 5 ms of wall-clock time too) for at most `ms`; the default
  // bound is generous, since a loaded machine delays the simulator's and the driver's threads.
  bool run_until(P pred, int ms = 20000) {
    if (!part.running()) part.start();
    for (int t = 0; t < ms; t += 5) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      part.run_for(std::chrono::milliseconds(5));
      if (pred()) return true;
    }
    return pred();
  }
  // Ready: homed (system state bit 0), fresh and not safe.
  bool ready() const { return so("valid") == 1 && so("safe") == 0 && (int(so("system_state")) & 1) && so("updates") > 5; }
};

}  // namespace mca::test
