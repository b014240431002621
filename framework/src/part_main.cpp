#include "mca/part_main.h"

#include <boost/program_options.hpp>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <thread>

#include "mca/config.h"

namespace po = boost::program_options;

namespace mca {

namespace {

struct Trace {
  Observer* obs = nullptr;
  std::ofstream out;
  std::vector<double> values;
  void drain() {
    if (!obs) return;
    uint64_t cycle;
    TimePoint t;
    while (obs->pop(cycle, t, values)) {
      out << std::setprecision(9) << to_seconds(t) << ',' << cycle;
      out << std::setprecision(12);
      for (double v : values) out << ',' << v;
      out << '\n';
    }
  }
};

void report_all(const Module& m, std::ostream& out) {
  m.report(out);
  if (auto* g = dynamic_cast<const Group*>(&m))
    for (const auto& c : g->children()) report_all(*c, out);
}

}  // namespace

int part_main(int argc, char** argv, const std::string& program, const std::string& default_config) {
  po::options_description opts("Options");
  std::string duration_text;
  long long cycles = 0;
  std::vector<std::string> sets, probes;
  std::string trace_file;
  opts.add_options()
    ("help,h", "show this help")
    ("duration,d", po::value(&duration_text), "run for this long, e.g. 10s or 500ms (simulated clock: virtual time; default 10s there; real clock: until Ctrl-C)")
    ("cycles,n", po::value(&cycles), "run this many cycles of the fastest loop")
    ("set,s", po::value(&sets)->composing(), "override a parameter: group.module.param=value (repeatable)")
    ("sim-clock", "run on the simulated clock: single thread, deterministic, as fast as possible")
    ("realtime", "ask for SCHED_FIFO priorities and mlockall (says once if not permitted)")
    ("trace", po::value(&trace_file), "write the probed elements of every cycle to this CSV file")
    ("probe", po::value(&probes)->composing(), "element to trace, e.g. axis.plant.so.position (repeatable, one loop)")
    ("quiet,q", "no summary");
  po::options_description hidden;
  std::string config;
  hidden.add_options()("config", po::value(&config));
  po::positional_options_description pos;
  pos.add("config", 1);
  po::options_description all;
  all.add(opts).add(hidden);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << program << ": " << e.what() << "\n(see " << program << " --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << "Usage: " << program << " [CONFIG] [options]\n"
              << "Runs a part from its YAML config"
              << (default_config.empty() ? "" : " (default: " + default_config + ")") << ".\n"
              << "Stops cleanly on Ctrl-C (SIGINT) or SIGTERM and prints a summary: cycles, overruns,\n"
              << "wake-up latency per loop, time and faults per module.\n\n"
              << opts
              << "\nExit codes: 0 success, 1 configuration error, 2 usage error, 3 a loop faulted.\n";
    return 0;
  }
  if (config.empty()) config = default_config;
  if (config.empty()) {
    std::cerr << program << ": no config file given\n(see " << program << " --help)\n";
    return 2;
  }
  if (vm.count("duration") && vm.count("cycles")) {
    std::cerr << program << ": give --duration or --cycles, not both\n";
    return 2;
  }
  if (!probes.empty() && trace_file.empty()) {
    std::cerr << program << ": --probe needs --trace FILE\n";
    return 2;
  }
  Duration duration{0};
  if (!duration_text.empty()) {
    try {
      duration = parse_duration(duration_text);
    } catch (const std::invalid_argument& e) {
      std::cerr << program << ": --duration: " << e.what() << "\n";
      return 2;
    }
  }
  const bool sim = vm.count("sim-clock") > 0;
  std::unique_ptr<Part> part;
  Trace trace;
  try {
    LoadOptions lo;
    lo.sets = sets;
    part = load_part(resolve_data_path(config), lo);
    if (vm.count("realtime")) part->request_realtime(true);
    part->use_sim_clock(sim);
    if (cycles < 0) {
      std::cerr << program << ": --cycles must be positive\n";
      return 2;
    }
    if (cycles > 0) {
      Duration fastest = part->loops().front()->config().period;
      for (const auto& l : part->loops()) fastest = std::min(fastest, l->config().period);
      duration = fastest * cycles;
    }
    if (!trace_file.empty()) {
      if (probes.empty()) {
        std::cerr << program << ": --trace needs at least one --probe ELEMENT\n";
        return 2;
      }
      Endpoint first = parse_endpoint(probes[0], {});
      Loop* l = part->loop_of(part->get(join(first.path, ".")));
      trace.obs = &part->observe(l->name(), probes, 1 << 14);
      trace.out.open(trace_file);
      if (!trace.out) {
        std::cerr << program << ": cannot write trace file '" << trace_file << "'\n";
        return 2;
      }
      trace.out << "time_s,cycle";
      for (const auto& p : probes) trace.out << ',' << p;
      trace.out << '\n';
    }
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  int rc = 0;
  try {
    part->start();
    if (!part->rt_warning().empty()) std::cerr << program << ": warning: " << part->rt_warning() << "\n";
    if (sim) {
      if (duration == Duration(0)) duration = std::chrono::seconds(10);
      const Duration chunk = std::chrono::milliseconds(100);
      Duration done{0};
      while (done < duration) {
        Duration step = std::min(chunk, duration - done);
        part->run_for(step);
        done += step;
        trace.drain();
      }
    } else {
      std::atomic<bool> finished{false};
      std::thread drainer([&] {
        while (!finished.load()) {
          trace.drain();
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      });
      bool ok = part->run_until_signal(duration);
      finished.store(true);
      drainer.join();
      if (!ok) rc = 3;
    }
    part->stop();
    trace.drain();
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
  if (!vm.count("quiet")) {
    part->print_summary(std::cout);
    report_all(part->root(), std::cout);
    if (trace.obs && trace.obs->dropped())
      std::cout << "trace: " << trace.obs->dropped() << " snapshots dropped (the writer fell behind)\n";
  }
  if (part->any_loop_faulted()) rc = 3;
  return rc;
}

}  // namespace mca
