// The element set every gripper module presents, so that a grasp controller drives any of them
// (sim.Gripper, gripper.Wsg50, later a Schunk PG70 or a Robotiq 2F module) and a config swaps
// one for another without touching the controller.
//
// Commands (CI): the controller streams the target opening as sim.Gripper takes it ("opening",
// mm); `command` selects what the target means - 0 follow it (position mode, the default: a
// module without `command` behaves the same), 1 grasp a part of that width, 2 release to it,
// 3 stop, 4 home, 5 acknowledge a fast stop. A command acts when `command` changes to it (a
// level, so an edge that copies on change carries it); "follow" acts whenever the target moves
// by more than the module's deadband. `speed` (mm/s) and `force_limit` (N) apply to the next
// motion.
// State (SO): the measured opening, speed and grip force, the grasp state (the WSG numbering,
// see GraspStateCode), the device's state flags (device-specific bits), the last error the
// device reported (its code; the module's health and stderr give its name), and the link:
// `connected`, `valid` (fresh state: what depends on it may act) and the state's age;
// `safe` is 1 while the module holds the gripper in its configured safe state.
#pragma once
#include "mca/element.h"

namespace mca::gripper {

enum class CommandCode { kFollow = 0, kGrasp = 1, kRelease = 2, kStop = 3, kHome = 4, kAckFastStop = 5 };
constexpr int kLastCommand = 5;

// Grasp states shared by all grippers (the WSG 50's own numbering; others map onto it).
enum class GraspStateCode { kIdle = 0, kGrasping = 1, kNoPart = 2, kPartLost = 3, kHolding = 4, kReleasing = 5, kPositioning = 6, kError = 7 };

// What a gripper does when its state goes stale or the device faults: stop the fingers,
// keep the grip (send nothing: a force-limited grasp holds its part), or open.
enum class SafeAction { kStop = 0, kKeep = 1, kOpen = 2 };

struct GripperCommands {
  explicit GripperCommands(Module* m)
      : opening{m, "opening", "mm", 110, "target opening (follow, grasp: the part's width, release)"},
        speed{m, "speed", "mm/s", 50, "finger speed of the next motion"},
        force_limit{m, "force_limit", "N", 20, "grip force limit"},
        command{m, "command", "", 0, "0 follow opening, 1 grasp, 2 release, 3 stop, 4 home, 5 acknowledge fast stop"} {}
  CiElement opening, speed, force_limit, command;
};

struct GripperState {
  explicit GripperState(Module* m)
      : opening{m, "opening", "mm", 0, "measured opening"},
        speed{m, "speed", "mm/s", 0, "measured finger speed"},
        force{m, "force", "N", 0, "measured grip force"},
        grasp_state{m, "grasp_state", "", 0, "0 idle 1 grasping 2 no part 3 part lost 4 holding 5 releasing 6 positioning 7 error"},
        system_state{m, "system_state", "", 0, "device state flags (device-specific bits)"},
        last_error{m, "last_error", "", 0, "last error code the device reported (0: none); its name in health and stderr"},
        connected{m, "connected", "", 0, "1 while the link is up"},
        valid{m, "valid", "", 0, "1 while connected and the state is fresh (at most max_state_age old)"},
        state_age_ms{m, "state_age_ms", "ms", -1, "age of the newest state (-1: none yet)"},
        safe{m, "safe", "", 0, "1 while the gripper is held in its safe state (stale state or a fault)"} {}
  SoElement opening, speed, force, grasp_state, system_state, last_error, connected, valid, state_age_ms, safe;
};

}  // namespace mca::gripper
