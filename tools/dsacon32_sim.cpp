// dsacon32_sim: a DSACON32 tactile controller simulator on TCP or a pseudo-terminal, for
// running the hand loop against the real driver without hardware.
#include <algorithm>
#include <iostream>

#include "common/sim_tool.h"
#include "tactile/dsacon_sim.h"

namespace po = boost::program_options;

int main(int argc, char** argv) {
  po::options_description opts("Options");
  int port = 5000, every = 10;
  double force = 3.0, u = 0, v = 0, seconds = 0;
  std::string fault = "none";
  opts.add_options()("help,h", "show this help")("port", po::value(&port), "TCP port on 127.0.0.1 (default 5000; 0 = any free)")(
      "pty", "serve on a new pseudo-terminal instead (prints its path)")("force", po::value(&force), "contact force in N (default 3)")(
      "u", po::value(&u), "contact position along the pad, mm from its centre")("v", po::value(&v), "contact position downwards, mm")(
      "fault", po::value(&fault), "inject: none, crc, truncate, garbage, length, silence, disconnect")(
      "fault-every", po::value(&every), "frames between injected faults (default 10)")(
      "seconds", po::value(&seconds), "stop after this long (default: until Ctrl-C)");
  po::variables_map vm;
  int rc = 0;
  if (!mca::tools::parse_command_line("dsacon32_sim", argc, argv, opts,
                                      "Usage: dsacon32_sim [--port N | --pty] [--force N] [--u MM] [--v MM] [--fault KIND --fault-every N]\n"
                                      "Simulates a DSACON32 controller with four 4x7 matrices (two per finger) showing one contact.\n",
                                      vm, rc))
    return rc;
  mca::tactile::SimulatorConfig c;
  c.use_pty = vm.count("pty") > 0;
  c.port = port;
  c.force_n = force;
  c.cu_mm = u;
  c.cv_mm = v;
  c.fault_every = std::max(1, every);
  if (!mca::tactile::parse_fault(fault, c.fault)) {
    std::cerr << "dsacon32_sim: unknown fault '" << fault << "'; known: none, crc, truncate, garbage, length, silence, disconnect\n";
    return 2;
  }
  const sigset_t set = mca::tools::block_stop_signals();
  mca::tactile::Dsacon32Simulator sim(c);
  if (!mca::tools::report_failure("dsacon32_sim", [&] { sim.start(); })) return 1;
  std::cout << "dsacon32_sim: serving on " << sim.address() << std::endl;
  mca::tools::run_until_stopped(set, seconds, 100);
  sim.stop();
  std::cout << "dsacon32_sim: " << sim.frames_sent() << " frames, " << sim.connections() << " connection(s), "
            << sim.faults_injected() << " fault(s) injected" << std::endl;
  return 0;
}
