// wsg50_sim: a Weiss Robotics WSG 50 gripper at its TCP protocol on 127.0.0.1, with a finger
// model and injectable faults, for running gripper.Wsg50 without hardware.
#include <iostream>

#include "common/sim_tool.h"
#include "gripper/wsg50_protocol.h"
#include "gripper/wsg50_sim.h"

namespace po = boost::program_options;
using namespace mca::gripper;

namespace {
bool parse_status(const std::string& s, uint16_t& code) {
  for (uint16_t c = 0; c <= wsg::E_FILE_EXISTS; ++c)
    if (s == wsg::status_name(c) || s == std::to_string(c)) return code = c, true;
  return false;
}
}  // namespace

int main(int argc, char** argv) {
  po::options_description opts("Options");
  int port = 1000, n = 1, delay = 300;
  double part = 0, stiffness = 4, seconds = 0, after = 0;
  std::string fault = "none", error = "E_CMD_FAILED";
  opts.add_options()("help,h", "show this help")("port", po::value(&port), "TCP port on 127.0.0.1 (default 1000, the WSG's; 0 = any free)")(
      "part-width", po::value(&part), "width of the part between the fingers, mm (default 0: none)")(
      "stiffness", po::value(&stiffness), "the part's stiffness, N/mm (default 4)")(
      "fault", po::value(&fault), "inject: none, drop (the connection, once), delay (every reply), crc (every n-th packet), "
                                  "error (reply to the next n motions), fast_stop (once)")(
      "fault-n", po::value(&n), "n of crc and error (default 1)")("fault-after", po::value(&after), "inject the fault after this many seconds (default 0)")(
      "delay-ms", po::value(&delay), "reply delay of 'delay' (default 300)")(
      "error-code", po::value(&error), "status of 'error', a name or number (default E_CMD_FAILED)")(
      "seconds", po::value(&seconds), "stop after this long (default: until Ctrl-C)");
  po::variables_map vm;
  int rc = 0;
  if (!mca::tools::parse_command_line("wsg50_sim", argc, argv, opts,
                                      "Usage: wsg50_sim [--port N] [--part-width MM] [--fault KIND [--fault-n N] [--fault-after S]] [--seconds S]\n"
                                      "Simulates a WSG 50 gripper: homing, pre-position, grasp, release, stop, fast stop, force limit,\n"
                                      "state values with automatic updates (docs/wsg50-protocol.md).\n",
                                      vm, rc))
    return rc;
  Wsg50SimConfig c;
  c.port = port;
  c.part_width = part;
  c.part_stiffness = stiffness;
  c.delay_ms = delay;
  Wsg50Fault f;
  if (!parse_fault(fault, f)) {
    std::cerr << "wsg50_sim: unknown fault '" << fault << "'; known: none, drop, delay, crc, error, fast_stop\n";
    return 2;
  }
  if (!parse_status(error, c.error_code)) {
    std::cerr << "wsg50_sim: unknown status '" << error << "'; expected E_SUCCESS .. E_FILE_EXISTS or 0..30\n";
    return 2;
  }
  const sigset_t set = mca::tools::block_stop_signals();
  Wsg50Simulator sim(c);
  if (!mca::tools::report_failure("wsg50_sim", [&] { sim.start(); })) return 1;
  std::cout << "wsg50_sim: serving on " << sim.address() << std::endl;
  bool injected = false;
  mca::tools::run_until_stopped(set, seconds, 20, [&](double t) {
    if (!injected && t >= after) sim.set_fault(f, n), injected = true;
  });
  sim.stop();
  const auto s = sim.snapshot();
  std::cout << "wsg50_sim: " << s.commands << " commands, " << s.connections << " connection(s), " << s.faults_injected
            << " fault(s) injected, " << s.crc_errors_in << " bad CRC(s) received; opening " << s.width << " mm, force " << s.force << " N"
            << std::endl;
  return 0;
}
