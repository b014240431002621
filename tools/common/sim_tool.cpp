// The simulator executables' shared frame (see sim_tool.h).
#include "sim_tool.h"

#include <chrono>

namespace po = boost::program_options;

namespace mca::tools {

bool parse_command_line(const char* prog, int argc, char** argv, const po::options_description& opts, const std::string& usage,
                        po::variables_map& vm, int& rc) {
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << prog << ": " << e.what() << " (see --help)\n";
    return rc = 2, false;
  }
  if (vm.count("help")) {
    std::cout << usage << "\n" << opts;
    return rc = 0, false;
  }
  return true;
}

sigset_t block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

void run_until_stopped(const sigset_t& set, double seconds, int tick_ms, const std::function<void(double)>& on_tick) {
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    timespec ts{tick_ms / 1000, long(tick_ms % 1000) * 1000000L};
    if (sigtimedwait(&set, nullptr, &ts) > 0) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (seconds > 0 && t >= seconds) return;
    if (on_tick) on_tick(t);
  }
}

}  // namespace mca::tools
