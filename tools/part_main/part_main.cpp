// The command line of `mca run` and of every part executable (mca/part_main.h), in steps:
// parse the options, load the part, attach the CSV trace, run, report.
#include "mca/part_main.h"

#include <boost/program_options.hpp>
#include <atomic>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <thread>

#include "mca/config.h"
#include "mca/registry.h"

namespace po = boost::program_options;

namespace mca {

namespace {

// What the command line asked for.
struct RunOptions {
  std::string config;
  Duration duration{0};
  long long cycles = 0;
  std::vector<std::string> sets, probes, plugins;
  std::string trace_file;
  bool sim = false, realtime = false, quiet = false;
};

// The probed elements of every cycle, written as CSV rows by drain().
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

// A usage error: printed with the program name, exit code 2.
struct UsageError {
  std::string message;
};

void report_all(const Module& m, std::ostream& out) {
  m.report(out);
  if (auto* g = dynamic_cast<const Group*>(&m))
    for (const auto& c : g->children()) report_all(*c, out);
}

// Step 1: options. Returns nullopt after --help (printed). Throws UsageError.
std::optional<RunOptions> parse_options(int argc, char** argv, const std::string& program,
                                        const std::string& default_config) {
  RunOptions o;
  po::options_description opts("Options");
  std::string duration_text;
  opts.add_options()
    ("help,h", "show this help")
    ("duration,d", po::value(&duration_text), "run for this long, e.g. 10s or 500ms (simulated clock: virtual time; default 10s there; real clock: until Ctrl-C)")
    ("cycles,n", po::value(&o.cycles), "run this many cycles of the fastest loop")
    ("set,s", po::value(&o.sets)->composing(), "override a parameter: group.module.param=value (repeatable; relative paths against the current directory)")
    ("plugin", po::value(&o.plugins)->composing(), "load a module library before the config (repeatable; the config's plugins: list does the same)")
    ("sim-clock", "run on the simulated clock: single thread, deterministic, as fast as possible")
    ("realtime", "ask for SCHED_FIFO priorities and mlockall (says once if not permitted)")
    ("trace", po::value(&o.trace_file), "write the probed elements of every cycle to this CSV file")
    ("probe", po::value(&o.probes)->composing(), "element to trace, e.g. axis.plant.so.position (repeatable, one loop)")
    ("quiet,q", "no summary");
  po::options_description hidden;
  hidden.add_options()("config", po::value(&o.config));
  po::positional_options_description pos;
  pos.add("config", 1);
  po::options_description all;
  all.add(opts).add(hidden);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError{e.what()};
  }
  if (vm.count("help")) {
    std::cout << "Usage: " << program << " [CONFIG] [options]\n"
              << "Runs a part from its YAML config"
              << (default_config.empty() ? "" : " (default: " + default_config + ")") << ".\n"
              << "Stops cleanly on Ctrl-C (SIGINT) or SIGTERM and prints a summary: cycles, overruns,\n"
              << "wake-up latency per loop, time and faults per module.\n\n"
              << opts
              << "\nExit codes: 0 success, 1 configuration error, 2 usage error, 3 a loop faulted.\n";
    return std::nullopt;
  }
  if (o.config.empty()) o.config = default_config;
  if (o.config.empty()) throw UsageError{"no config file given"};
  if (vm.count("duration") && vm.count("cycles")) throw UsageError{"give --duration or --cycles, not both"};
  if (o.cycles < 0) throw UsageError{"--cycles must be positive"};
  if (!o.probes.empty() && o.trace_file.empty()) throw UsageError{"--probe needs --trace FILE"};
  if (!o.trace_file.empty() && o.probes.empty()) throw UsageError{"--trace needs at least one --probe ELEMENT"};
  if (!duration_text.empty()) {
    try {
      o.duration = parse_duration(duration_text);
    } catch (const std::invalid_argument& e) {
      throw UsageError{std::string("--duration: ") + e.what()};
    }
  }
  o.sim = vm.count("sim-clock") > 0;
  o.realtime = vm.count("realtime") > 0;
  o.quiet = vm.count("quiet") > 0;
  return o;
}

// Step 2: the part, with the clock and duration asked for. Throws ConfigError.
std::unique_ptr<Part> load(RunOptions& o) {
  for (const auto& p : o.plugins) {
    try {
      load_plugin(p);
    } catch (const std::exception& e) {
      throw ConfigError(SourceLocation{"--plugin " + p, 0, 0}, e.what());
    }
  }
  LoadOptions lo;
  lo.sets = o.sets;
  std::unique_ptr<Part> part = load_part(o.config, lo);
  if (o.realtime) part->request_realtime(true);
  part->use_sim_clock(o.sim);
  if (o.cycles > 0) {
    Duration fastest = part->loops().front()->config().period;
    for (const auto& l : part->loops()) fastest = std::min(fastest, l->config().period);
    o.duration = fastest * o.cycles;
  }
  return part;
}

// Step 3: the CSV trace of the probed elements (all of one loop). Throws ConfigError/UsageError.
void attach_trace(Part& part, const RunOptions& o, Trace& trace) {
  if (o.trace_file.empty()) return;
  Endpoint first = parse_endpoint(o.probes[0], {});
  Loop* l = part.loop_of(part.get(join(first.path, ".")));
  if (!l) throw ConfigError("--probe " + o.probes[0] + ": the element belongs to no loop; probe a module inside a group");
  trace.obs = &part.observe(l->name(), o.probes, 1 << 14);
  trace.out.open(o.trace_file);
  if (!trace.out) throw UsageError{"cannot write trace file '" + o.trace_file + "'"};
  trace.out << "time_s,cycle";
  for (const auto& p : o.probes) trace.out << ',' << p;
  trace.out << '\n';
}

// Step 4: run until the duration, a signal or a faulted loop; returns the exit code (0 or 3).
int run(Part& part, RunOptions& o, Trace& trace, const std::string& program) {
  int rc = 0;
  part.start();
  if (!part.rt_warning().empty()) std::cerr << program << ": warning: " << part.rt_warning() << "\n";
  if (o.sim) {
    if (o.duration == Duration(0)) o.duration = std::chrono::seconds(10);
    const Duration chunk = std::chrono::milliseconds(100);
    for (Duration done{0}; done < o.duration;) {
      Duration step = std::min(chunk, o.duration - done);
      part.run_for(step);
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
    bool ok = part.run_until_signal(o.duration);
    finished.store(true);
    drainer.join();
    if (!ok) rc = 3;
  }
  part.stop();
  trace.drain();
  return rc;
}

// Step 5: summary, module reports, trace drops.
void report(const Part& part, const Trace& trace) {
  part.print_summary(std::cout);
  report_all(part.root(), std::cout);
  if (trace.obs && trace.obs->dropped())
    std::cout << "trace: " << trace.obs->dropped() << " snapshots dropped (the writer fell behind)\n";
}

}  // namespace

int part_main(int argc, char** argv, const std::string& program, const std::string& default_config) {
  std::optional<RunOptions> o;
  std::unique_ptr<Part> part;
  Trace trace;
  try {
    o = parse_options(argc, argv, program, default_config);
    if (!o) return 0;
    part = load(*o);
    attach_trace(*part, *o, trace);
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.message << "\n(see " << program << " --help)\n";
    return 2;
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
  int rc = 0;
  try {
    rc = run(*part, *o, trace, program);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
  if (!o->quiet) report(*part, trace);
  if (part->any_loop_faulted()) rc = 3;
  return rc;
}

}  // namespace mca
