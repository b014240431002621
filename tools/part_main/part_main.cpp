// The command line of `mca run` and of every part executable (mca/part_main.h), in steps:
// parse the options, load the part, attach the CSV trace, run, report.
#include "mca/part_main.h"

#include <pthread.h>
#include <signal.h>
#include <string.h>

#include <boost/program_options.hpp>
#include <atomic>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <thread>

#include "mca/config.h"
#ifdef MCA_HAVE_DDS
#include "mca/dds_bridge.h"
#include "mca/remote_config.h"
#endif
#include "mca/live_server.h"
#include "mca/recorder.h"
#include "mca/registry.h"
#include "mca/thread.h"
#include "mca/say.h"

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
  std::string record_file, record_compression;
  std::vector<std::string> record_select;
  bool sim = false, realtime = false, quiet = false;
  int domain = -1;  // --domain: the DDS domain of the remote: block (-1: the config's)
  int live_port = -1;  // --live [PORT]; -1 = not given
};

// The probed elements of every cycle, written as CSV rows by drain().
struct Trace {
  Observer* obs = nullptr;
  std::ofstream out;
  void drain() {
    if (!obs) return;
    while (std::optional<Sample> s = obs->pop()) {
      out << std::setprecision(9) << to_seconds(s->time) << ',' << s->cycle;
      out << std::setprecision(12);
      for (double v : s->values) out << ',' << v;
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

void print_help(const std::string& program, const std::string& default_config, const po::options_description& opts) {
  std::cout << "Usage: " << program << " [CONFIG] [options]\n"
            << "Runs a part from its YAML config"
            << (default_config.empty() ? "" : " (default: " + default_config + ")") << ".\n"
            << "Stops cleanly on Ctrl-C (SIGINT) or SIGTERM and prints a summary: cycles, overruns,\n"
            << "wake-up latency per loop, time and faults per module.\n\n"
            << opts
            << "\nOn the real clock it prints 'mca: running' on stderr once every loop runs.\n"
            << "Recording (--record or 'record:' in the config) writes an indexed MCAP file that Foxglove and the\n"
            << "MCAP tools open; Ctrl-C ends it complete. Inspect it with 'mca mcap info FILE'.\n"
            << "Live view (--live or 'live:' in the config): connect Foxglove to the ws:// URL it prints, or use\n"
            << "'mca live list|echo|get|set URL'. It binds 127.0.0.1; parameters and inputs are read-only unless\n"
            << "live.allow_writes is true.\n"
            << "Exit codes: 0 success, 1 configuration error, 2 usage error, 3 a loop faulted, 4 a module\n"
            << "faulted, 5 the recording failed and record.required is set, 130/143/129 interrupted by\n"
            << "SIGINT/SIGTERM/SIGHUP before starting.\n";
}

// The option values checked against each other and their ranges; fills in the defaults. Throws UsageError.
void check_options(RunOptions& o, const po::variables_map& vm, const std::string& duration_text, const std::string& default_config) {
  if (o.config.empty()) o.config = default_config;
  if (o.config.empty()) throw UsageError{"no config file given"};
  if (vm.count("domain") && (o.domain < 0 || o.domain > 232)) throw UsageError{"--domain " + std::to_string(o.domain) + " is out of range (0..232)"};
  if (vm.count("duration") && vm.count("cycles")) throw UsageError{"give --duration or --cycles, not both"};
  if (o.cycles < 0) throw UsageError{"--cycles must be positive"};
  if (!o.probes.empty() && o.trace_file.empty()) throw UsageError{"--probe needs --trace FILE"};
  if (!o.trace_file.empty() && o.probes.empty()) throw UsageError{"--trace needs at least one --probe ELEMENT"};
  if (o.record_file.empty() && vm.count("record")) throw UsageError{"--record needs a file name"};
  for (const auto& s : o.record_select)
    if (s.empty() || s[0] != '/') throw UsageError{"--record-select '" + s + "' must start with '/', like '/hand/*'"};
  if (!o.record_compression.empty() && !mcap::parse_compression(o.record_compression))
    throw UsageError{"--record-compression '" + o.record_compression + "': known: none, zstd, lz4"};
  if (vm.count("live") && (o.live_port < -2 || o.live_port == -1 || o.live_port > 65535))
    throw UsageError{"--live " + std::to_string(o.live_port) + ": a port is 0 .. 65535"};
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
    ("record", po::value(&o.record_file), "record every channel (or the --record-select ones) into this MCAP file (overrides the config's record.file)")
    ("record-select", po::value(&o.record_select)->composing(), "record only topics matching this glob, e.g. '/hand/*' (repeatable)")
    ("record-compression", po::value(&o.record_compression), "chunk compression of the recording: zstd (default), lz4 or none")
    ("domain", po::value(&o.domain), "DDS domain id of the config's remote: block (overrides remote.domain; 0..232)")
    ("live", po::value<int>(&o.live_port)->implicit_value(-2), "serve the part live (Foxglove WebSocket) on this port (default: the config's live.port or 8765; 0 = any free port); says 'mca: live: ws://...' on stderr")
    ("quiet,q", "no summary");
  po::options_description hidden;
  hidden.add_options()("config", po::value(&o.config));
  po::positional_options_description pos;
  pos.add("config", 1);
  po::options_description all;
  all.add(opts).add(hidden);
  po::variables_map vm;
  try {
    // `--live 8765` (a separate port number) reads as `--live=8765`
    std::vector<std::string> args(argv + 1, argv + argc);
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == "--live" && !args[i + 1].empty() && args[i + 1].find_first_not_of("0123456789") == std::string::npos) {
        args[i] += "=" + args[i + 1];
        args.erase(args.begin() + long(i) + 1);
      }
    po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError{e.what()};
  }
  if (vm.count("help")) {
    print_help(program, default_config, opts);
    return std::nullopt;
  }
  check_options(o, vm, duration_text, default_config);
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

// Step 3a: the recording asked for by the config or the command line (the command line wins).
std::unique_ptr<Recorder> attach_recorder(Part& part, const RunOptions& o) {
  RecordConfig rc = record_config(static_cast<const Part&>(part));
  if (!o.record_file.empty()) {
    rc.file = o.record_file;
    rc.where = SourceLocation{"--record " + o.record_file, 0, 0};
    rc.where_of.erase("file");  // the config's file: is not the one recorded into
  }
  if (!o.record_select.empty()) {
    rc.select = o.record_select;
    for (size_t i = 0; i < o.record_select.size(); ++i)
      rc.where_of["select." + std::to_string(i)] = SourceLocation{"--record-select " + o.record_select[i], 0, 0};
  }
  if (!o.record_compression.empty()) {
    rc.compression = o.record_compression;
    rc.where_of["compression"] = SourceLocation{"--record-compression " + o.record_compression, 0, 0};
  }
  if (rc.file.empty()) {
    if (!o.record_select.empty() || !o.record_compression.empty())
      throw UsageError{"--record-select and --record-compression need --record FILE (or record: in the config)"};
    return nullptr;
  }
  return std::make_unique<Recorder>(part, rc);
}

// Step 3b: the remote edges of the config's `remote:` block (mcakit::dds). Without Cyclone
// DDS the `remote:` section itself refuses the config at load, so there is nothing to run.
#ifdef MCA_HAVE_DDS
using RemoteBridge = DdsBridge;
std::unique_ptr<RemoteBridge> attach_remote(Part& part, const RunOptions& o) {
  if (!remote_config(static_cast<const Part&>(part)).enabled) {
    if (o.domain >= 0) throw UsageError{"--domain needs a config with a remote: block"};
    return nullptr;
  }
  if (o.domain >= 0) {
    remote_config(part).domain = o.domain;
    remote_config(part).domain_from = "--domain";
  }
  return std::make_unique<DdsBridge>(part);
}
#else
struct RemoteBridge {
  void start() {}
  void stop() {}
  void print_summary(std::ostream&) const {}
};
std::unique_ptr<RemoteBridge> attach_remote(Part&, const RunOptions& o) {
  if (o.domain >= 0) throw UsageError{"--domain needs mcakit::dds, which this build leaves out"};
  return nullptr;
}
#endif

// Step 3b: the live server asked for by the config or the command line (the port of the
// command line wins).
std::unique_ptr<LiveServer> attach_live(Part& part, const RunOptions& o) {
  LiveConfig lc = live_config(static_cast<const Part&>(part));
  if (o.live_port != -1) {
    lc.enabled = true;
    if (o.live_port >= 0) lc.port = o.live_port;
  }
  if (!lc.enabled) return nullptr;
  return std::make_unique<LiveServer>(part, lc);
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

const char* signal_name(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "signal";
  }
}

// Blocks the stop signals as early as the process allows: at static initialisation of the
// executable (before main and before any library starts a thread), and again in part_main.
void block_stop_signals() {
  sigset_t set = Part::stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}
[[maybe_unused]] const bool kStopSignalsBlocked = (block_stop_signals(), true);

// A stop signal (SIGINT, SIGTERM, SIGHUP) that is pending, taken; 0 if none. They are blocked
// in every thread from the start of part_main, so they wait here instead of killing the process.
int take_pending_signal() {
  sigset_t set = Part::stop_signals();
  timespec zero{0, 0};
  int sig = sigtimedwait(&set, nullptr, &zero);
  return sig > 0 ? sig : 0;
}

void say_stopping(const std::string& program, int sig) { if (sig) say_line(program + ": " + signal_name(sig) + ": stopping"); }

// Step 4: run until the duration, a signal or a faulted loop; returns the exit code (0 or 3).
int run(Part& part, RunOptions& o, Trace& trace, Recorder* recorder, RemoteBridge* remote, LiveServer* live,
        const std::string& program) {
  int rc = 0;
  part.start();
  if (recorder) recorder->start();
  if (remote) remote->start();
  if (live) {
    live->start();
    // The readiness line of the live view: clients may connect from here on.
    say_line("mca: live: " + live->url());
  }
  if (!part.rt_warning().empty()) say_line(program + ": warning: " + part.rt_warning());
  // Simulated clock: in chunks of about 100 ms of virtual time, so that the trace drains and a
  // Ctrl-C is seen between them. chunk_done(): false when a stop signal came.
  auto chunk_done = [&] {
    trace.drain();
    if (int sig = take_pending_signal()) {
      say_stopping(program, sig);
      return false;
    }
    return true;
  };
  if (o.sim && o.cycles > 0) {
    // headless stepping: exactly --cycles cycles of the fastest loop (Part::run_cycles)
    Duration fastest = part.loops().front()->config().period;
    for (const auto& l : part.loops()) fastest = std::min(fastest, l->config().period);
    const uint64_t chunk = uint64_t(std::max<int64_t>(1, std::chrono::milliseconds(100) / fastest));
    for (uint64_t done = 0; done < uint64_t(o.cycles);) {
      const uint64_t k = std::min<uint64_t>(chunk, uint64_t(o.cycles) - done);
      part.run_cycles(k);
      done += k;
      if (!chunk_done()) break;
    }
  } else if (o.sim) {
    if (o.duration == Duration(0)) o.duration = std::chrono::seconds(10);
    const Duration chunk = std::chrono::milliseconds(100);
    for (Duration done{0}; done < o.duration;) {
      Duration step = std::min(chunk, o.duration - done);
      part.run_for(step);
      done += step;
      if (!chunk_done()) break;
    }
  } else {
    std::atomic<bool> finished{false};
    std::thread drainer = start_named_thread("mca:trace", [&] {
      while (!finished.load()) {
        trace.drain();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    // The readiness line: every loop runs and the stop signals are handled from here on.
    say_line("mca: running");
    int sig = 0;
    bool ok = part.run_until_signal(o.duration, &sig);
    say_stopping(program, sig);  // a second signal from here on stays pending: it cannot cut the summary
    finished.store(true);
    drainer.join();
    if (!ok) rc = 3;
  }
  if (live) live->stop();
  if (remote) remote->stop();
  part.stop();
  trace.drain();
  if (recorder) recorder->stop();
  return rc;
}

// Step 5: summary, module reports, trace drops.
void report(const Part& part, const Trace& trace, const Recorder* recorder, const RemoteBridge* remote,
            const LiveServer* live) {
  part.print_summary(std::cout);
  report_all(part.root(), std::cout);
  if (recorder) recorder->print_summary(std::cout);
  if (remote) remote->print_summary(std::cout);
  if (live) live->print_summary(std::cout);
  if (trace.obs && trace.obs->dropped())
    std::cout << "trace: " << trace.obs->dropped() << " snapshots dropped (the writer fell behind)\n";
}

// Step 6: a module fault in the run is said last and gives exit code 4.
size_t faulted_modules(const Module& m, std::string& which) {
  size_t n = 0;
  if (auto* g = dynamic_cast<const Group*>(&m)) {
    for (const auto& c : g->children()) n += faulted_modules(*c, which);
  } else if (m.stats().faults) {
    which += (which.empty() ? "" : ", ") + m.path() + " (" + std::to_string(m.stats().faults) + " fault" +
             (m.stats().faults > 1 ? "s" : "") + ")";
    ++n;
  }
  return n;
}

}  // namespace

int part_main(int argc, char** argv, const std::string& program, const std::string& default_config) {
  // First of all: block the stop signals in this thread, so that every thread created later -
  // by plugins, modules (I/O, writers), loops - inherits the mask, and a Ctrl-C during loading
  // (config, plugins, scene rendering) waits instead of killing the process. The part takes
  // them with sigtimedwait while it runs; they stay blocked when part_main returns.
  block_stop_signals();
  std::optional<RunOptions> o;
  std::unique_ptr<Part> part;
  std::unique_ptr<Recorder> recorder;  // destroyed before the part
  std::unique_ptr<RemoteBridge> remote;  // likewise
  std::unique_ptr<LiveServer> live;    // likewise
  Trace trace;
  try {
    o = parse_options(argc, argv, program, default_config);
    if (!o) return 0;
    part = load(*o);
    attach_trace(*part, *o, trace);
    recorder = attach_recorder(*part, *o);
    remote = attach_remote(*part, *o);
    live = attach_live(*part, *o);
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.message << "\n(see " << program << " --help)\n";
    return 2;
  } catch (const RecordStartError& e) {  // 5 when the recording is required
    std::cerr << e.what() << "\n";
    return e.exit_code();
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
  if (int sig = take_pending_signal()) {
    std::cerr << program << ": interrupted (" << signal_name(sig) << ") before starting\n";
    return 128 + sig;
  }
  int rc = 0;
  try {
    rc = run(*part, *o, trace, recorder.get(), remote.get(), live.get(), program);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
  if (!o->quiet) report(*part, trace, recorder.get(), remote.get(), live.get());
  if (part->any_loop_faulted()) rc = 3;
  if (recorder && recorder->failed() && record_config(static_cast<const Part&>(*part)).required) rc = 5;
  std::string which;
  if (size_t n = faulted_modules(part->root(), which)) {
    std::cout.flush();
    std::cerr << program << ": " << n << " module" << (n > 1 ? "s" : "") << " faulted: " << which << "\n";
    if (rc == 0) rc = 4;
  }
  return rc;
}

}  // namespace mca
