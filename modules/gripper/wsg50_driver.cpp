// gripper.Wsg50: the driver of a Weiss Robotics WSG 50 parallel gripper over TCP
// ("tcp:HOST:PORT"; protocol: wsg50_protocol.h, I/O thread and safe state: wsg50_link.h).
// It presents the gripper interface (gripper_interface.h), so the grasp controller drives it
// as it drives sim.Gripper: CI opening (followed as a position target), speed, force_limit,
// command; SO the measured opening, speed and force, grasping and system state, the last
// device error, connected / valid / state age and safe. The loop only posts the command
// and takes the newest state from mailboxes: sense() and control() never block or allocate.
// When the state is stale or the link or the device faults, `valid` falls to 0 (if the state
// is old), `safe` rises to 1 and `fault` says why; the gripper is put into the safe state the
// parameter `safe_action` names (stop, keep, open), and no motion of the loop's is sent until
// the state is fresh again. Each change is said once on stderr; health() counts them.
#include <chrono>
#include <ostream>
#include <stdexcept>

#include "gripper/gripper_interface.h"
#include "gripper/wsg50_link.h"
#include "mca/registry.h"

namespace mca::gripper {

class Wsg50Driver : public Module {
 public:
  GripperCommands cmd{this};
  GripperState state{this};
  SoElement fast_stop{this, "fast_stop", "", 0, "1 while the gripper is fast-stopped (command 5 acknowledges)"};
  SoElement fault{this, "fault", "", 0,
                  "why safe: 0 none, 1 cannot connect, 2 disconnected, 3 timeout, 4 bad CRC, 5 stale state, 6 device error, 7 fast stop"};
  SoElement updates{this, "updates", "", 0, "state updates received"};
  SoElement replies{this, "replies", "", 0, "packets received"};
  SoElement answered{this, "answered", "", 0, "first replies to the driver's commands"};
  SoElement crc_errors{this, "crc_errors", "", 0, "packets with a bad CRC"};
  SoElement timeouts{this, "timeouts", "", 0, "replies or updates that did not come in time"};
  SoElement reconnects{this, "reconnects", "", 0, "connections made after the first"};
  SoElement error_replies{this, "error_replies", "", 0, "E_* replies of the device"};
  SoElement round_trip_ms{this, "round_trip_ms", "ms", -1, "last command's round trip (sent to first reply)"};

  Parameter<std::string> address{this, "address", "tcp:127.0.0.1:1000", ParamInfo().describe("'tcp:HOST:PORT' of the gripper (the WSG's default port is 1000)")};
  Parameter<int> timeout_ms{this, "timeout_ms", 300, ParamInfo().range(10, 60000).unit("ms").describe("silence or a missing reply after which the link is reset")};
  Parameter<int> backoff_ms{this, "backoff_ms", 50, ParamInfo().range(1, 60000).unit("ms").describe("first reconnect delay (doubles)")};
  Parameter<int> max_backoff_ms{this, "max_backoff_ms", 2000, ParamInfo().range(1, 600000).unit("ms")};
  Parameter<int> update_period_ms{this, "update_period_ms", 10, ParamInfo().range(1, 1000).unit("ms").describe("period of the gripper's automatic updates")};
  Parameter<double> max_state_age{this, "max_state_age", 100, ParamInfo().range(1, 60000).unit("ms").describe("older state is stale: valid = 0, safe state")};
  Parameter<int> recover_ms{this, "recover_ms", 100, ParamInfo().range(0, 60000).unit("ms").describe("fresh state needed to leave the safe state")};
  EnumParameter<SafeAction> safe_action{this, "safe_action", SafeAction::kStop,
                                        {{"stop", SafeAction::kStop}, {"keep", SafeAction::kKeep}, {"open", SafeAction::kOpen}},
                                        ParamInfo().describe("on stale state or a fault: stop the fingers, keep the grip, or open")};
  Parameter<double> open_width{this, "open_width", 110, ParamInfo().range(0, 1000).unit("mm").describe("opening of the 'open' safe action")};
  Parameter<double> safe_speed{this, "safe_speed", 50, ParamInfo().range(0.1, 1000).unit("mm/s").describe("speed of the safe action (and of commands with speed 0)")};
  Parameter<double> deadband{this, "deadband", 0.2, ParamInfo().range(0, 100).unit("mm").describe("target change that 'follow' sends as a new pre-position")};
  Parameter<bool> home_on_connect{this, "home_on_connect", true, ParamInfo().describe("home the fingers on the first connection")};

  void configure() override {
    const std::string a = address();
    const size_t c = a.rfind(':');
    if (a.rfind("tcp:", 0) != 0 || c == std::string::npos || c <= 4)
      throw std::invalid_argument("parameter 'address': expected 'tcp:HOST:PORT', got '" + a + "'");
    cfg_.host = a.substr(4, c - 4);
    try {
      cfg_.port = std::stoi(a.substr(c + 1));
    } catch (const std::exception&) {
      cfg_.port = -1;
    }
    if (cfg_.port <= 0 || cfg_.port > 65535) throw std::invalid_argument("parameter 'address': bad port in '" + a + "' (expected 1..65535)");
  }
  void start() override {
    cfg_.name = path();
    cfg_.timeout_ms = timeout_ms(), cfg_.backoff_ms = backoff_ms(), cfg_.max_backoff_ms = max_backoff_ms();
    cfg_.update_period_ms = update_period_ms(), cfg_.recover_ms = recover_ms(), cfg_.max_state_age_ms = max_state_age();
    cfg_.safe_action = safe_action(), cfg_.open_width = open_width(), cfg_.safe_speed = safe_speed(), cfg_.deadband = deadband();
    cfg_.home_on_connect = home_on_connect();
    have_ = false;
    posted_ = false;
    link_.start(cfg_);
  }
  void stop() override { link_.stop(); }
  bool needs_real_time_io() const override { return true; }
  void health(std::ostream& os) const override {
    const LinkCounters& n = link_.counters();
    os << "state updates " << n.updates.load() << ", commands " << n.commands.load() << ", error replies " << n.error_replies.load();
    if (n.last_error.load()) os << " (last " << wsg::status_name(uint16_t(n.last_error.load())) << ")";
    os << ", crc errors " << n.crc_errors.load() << ", timeouts " << n.timeouts.load() << ", reconnects " << n.reconnects.load()
       << ", fast stops " << n.fast_stops.load() << ", safe states " << n.safe_entries.load();
    if (n.safe.load()) os << " (now: " << to_string(LinkFault(n.fault.load())) << ")";
  }

  void sense() override {
    if (link_.take_state(s_)) have_ = true;
    const LinkCounters& n = link_.counters();
    const double age = have_ && s_.stamp_ns > 0 ? (steady_ns() - s_.stamp_ns) * 1e-6 : -1.0;
    const bool connected = n.connected.load() != 0;
    const bool fresh = connected && age >= 0 && age <= link_.max_state_age_ms();
    state.opening.set(s_.opening);
    state.speed.set(s_.speed);
    state.force.set(s_.force);
    state.grasp_state.set(s_.grasp_state);
    state.system_state.set(s_.system_state);
    state.last_error.set(double(n.last_error.load()));
    state.connected.set(connected);
    state.valid.set(fresh);
    state.state_age_ms.set(age);
    state.safe.set(n.safe.load());
    fast_stop.set(n.fast_stop.load());
    fault.set(n.fault.load());
    updates.set(double(n.updates.load()));
    replies.set(double(n.replies.load()));
    answered.set(double(n.answered.load()));
    crc_errors.set(double(n.crc_errors.load()));
    timeouts.set(double(n.timeouts.load()));
    reconnects.set(double(n.reconnects.load()));
    error_replies.set(double(n.error_replies.load()));
    round_trip_ms.set(n.round_trip_ms.load());
  }
  void control() override {
    if (posted_ && !controller_input_changed()) return;
    posted_ = true;
    link_.post_command(cmd.opening(), cmd.speed(), cmd.force_limit(), cmd.command());
  }

 private:
  static double steady_ns() { return double(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count()); }
  LinkConfig cfg_;
  Wsg50Link link_;
  LinkState s_{};
  bool have_ = false, posted_ = false;
};

}  // namespace mca::gripper

MCA_REGISTER_MODULE(mca::gripper::Wsg50Driver, "gripper.Wsg50",
                    "driver of a Weiss Robotics WSG 50 parallel gripper over TCP (the gripper interface of sim.Gripper)")
