// mca: the command line of mcakit.
//   mca run CONFIG [options]     run a part (see `mca run --help`)
//   mca check CONFIG [--set ..]  validate a config without running it
//   mca graph CONFIG [-o FILE]   Graphviz DOT of groups, modules, edges, mailboxes
//   mca modules [TYPE]           registered module types with vectors, parameters, blackboards
//   mca mcap info|echo|recover   look into MCAP recordings
//   mca live list|echo|get|set   watch and steer a part run with --live
#include <boost/program_options.hpp>
#include <fstream>
#include <iostream>

#include "commands.h"
#include "mca/channels.h"
#include "mca/config.h"
#include "mca/on_demand.h"
#include "mca/part_main.h"
#include "mca/registry.h"

namespace po = boost::program_options;

static const char* kUsage =
    "Usage: mca COMMAND [ARGS]\n"
    "Commands:\n"
    "  run CONFIG [options]       run a part (mca run --help for the options)\n"
    "  check CONFIG [--set p=v]   load and validate a config, print what it contains\n"
    "  graph CONFIG [-o FILE]     write the part's graph as Graphviz DOT (stdout by default)\n"
    "  modules [--plugin LIB] [--markdown] [TYPE]  list module types (vectors, parameters, blackboards)\n"
    "  render-scene SCENE --out DIR   render a synthetic stereo scene to PNG pairs\n"
    "  stereo-match --calib F --left L --right R (--points P | --detect N) --csv OUT\n"
    "                             match points along epipolar lines (eqs. 11-13)\n"
    "  calibrate (--list F | --left G --right G | --capture L R) --out F\n"
    "                             stereo calibration from chessboards (image files or two live cameras)\n"
    "  mcap info|echo|recover ... look into MCAP recordings (mca mcap --help)\n"
    "  live list|echo|get|set URL ...  watch and steer a part run with --live (mca live --help)\n"
    "  launch FILE [-- ARGS]      start, watch and stop several parts together (mca launch --help)\n"
    "Exit codes: 0 success, 1 configuration error, 2 usage error, 3 a loop faulted.\n";

static int check_or_graph(int argc, char** argv, bool graph) {
  const std::string cmd = graph ? "mca graph" : "mca check";
  po::options_description opts("Options");
  std::vector<std::string> sets, plugins;
  std::string output;
  opts.add_options()("help,h", "show this help")("set,s", po::value(&sets)->composing(), "override a parameter: group.module.param=value")(
      "plugin", po::value(&plugins)->composing(), "load a module library before the config (repeatable)");
  if (graph) opts.add_options()("output,o", po::value(&output), "write the DOT text to this file");
  std::string config;
  po::variables_map vm;
  if (!mca::tool::parse_args(argc, argv, opts, "config", &config, vm, cmd)) return 2;
  if (vm.count("help")) {
    std::cout << "Usage: " << cmd << " CONFIG [options]\n"
              << (graph ? "Writes the part as Graphviz DOT: groups as clusters, modules, edges labelled with element\n"
                          "names, cross-loop mailboxes in red. Render with: dot -Tsvg part.dot -o part.svg\n\n"
                        : "Loads, validates and builds a part without running it.\n\n")
              << opts;
    return 0;
  }
  if (config.empty()) {
    std::cerr << cmd << ": no config file given\n";
    return 2;
  }
  try {
    for (const auto& p : plugins) {
      try {
        mca::load_plugin(p);
      } catch (const std::exception& e) {
        throw mca::ConfigError(mca::SourceLocation{"--plugin " + p, 0, 0}, e.what());
      }
    }
    mca::LoadOptions lo;
    lo.sets = sets;
    auto part = mca::load_part(config, lo);
    if (graph) {
      if (output.empty()) {
        mca::tool::write_dot(*part, std::cout);
      } else {
        std::ofstream f(output);
        if (!f) {
          std::cerr << cmd << ": cannot write '" << output << "'\n";
          return 2;
        }
        mca::tool::write_dot(*part, f);
      }
      return 0;
    }
    size_t modules = 0, groups = 0, cross = 0;
    std::function<void(const mca::Module&)> count = [&](const mca::Module& m) {
      if (auto* g = dynamic_cast<const mca::Group*>(&m)) {
        ++groups;
        for (const auto& c : g->children()) count(*c);
      } else {
        ++modules;
      }
    };
    count(part->root());
    for (const auto& e : part->edges()) cross += e.cross_loop;
    std::cout << "OK: part '" << part->name() << "': " << part->loops().size() << " loop(s), " << groups - 1
              << " group(s), " << modules << " module(s), " << part->edges().size() << " edge(s) (" << cross
              << " cross-loop), " << part->blackboards().size() << " blackboard(s)\n";
    for (const auto& l : part->loops()) {
      std::cout << "  loop " << l->name() << " (" << mca::format_duration(l->config().period) << "): ";
      std::string sep;
      for (auto* g : l->groups()) {
        std::cout << sep << g->name();
        sep = ", ";
      }
      std::cout << "\n";
    }
    return 0;
  } catch (const mca::ConfigError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {  // never an abort: whatever escaped is still a config error
    std::cerr << cmd << ": " << config << ": " << e.what() << "\n";
    return 1;
  }
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::cout << kUsage;
    return 0;
  }
  mca::tool::add_on_demand_libraries();
  if (cmd == "run") return mca::part_main(argc - 1, argv + 1, "mca run", "");
  if (cmd == "check") return check_or_graph(argc - 1, argv + 1, false);
  if (cmd == "graph") return check_or_graph(argc - 1, argv + 1, true);
  if (cmd == "render-scene" || cmd == "stereo-match" || cmd == "calibrate")
    return mca::tool::run_vision_command(cmd, argc - 1, argv + 1);
  if (cmd == "mcap") return mca::tool::mcap_command(argc - 1, argv + 1);
  if (cmd == "live") return mca::tool::live_command(argc - 1, argv + 1);
  if (cmd == "launch") return mca::tool::launch_command(argc - 1, argv + 1);
  if (cmd == "modules") {
    std::string only;
    bool markdown = false;
    // every module library first (not for --help), so that a plugin's type clashing with one is reported
    bool help = false;
    for (int i = 2; i < argc; ++i) help = help || std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h";
    try {
      if (!help) mca::load_all_on_demand();
    } catch (const std::exception& e) {
      std::cerr << "mca modules: " << e.what() << "\n";
      return 1;
    }
    for (int i = 2; i < argc; ++i) {
      std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        std::cout << "Usage: mca modules [--plugin LIB.so]... [--markdown] [TYPE]\nLists every registered module type (or one) with "
                     "its vectors, parameters and blackboard ports, then the blackboard types.\n"
                     "  --plugin LIB.so  load a module library first (repeatable)\n"
                     "  --markdown       print the module reference as Markdown (docs/modules.md)\n";
        return 0;
      }
      if (a == "--markdown") {
        markdown = true;
        continue;
      }
      if (a == "--plugin") {
        if (i + 1 >= argc) {
          std::cerr << "mca modules: --plugin needs a path\n";
          return 2;
        }
        try {
          mca::load_plugin(argv[++i]);
        } catch (const std::exception& e) {
          std::cerr << "mca modules: " << e.what() << "\n";
          return 1;
        }
      } else if (only.empty() && a[0] != '-') {
        only = a;
      } else {
        std::cerr << "mca modules: unexpected argument '" << a << "'\n";
        return 2;
      }
    }
    try {
      return mca::tool::list_modules(std::cout, std::cerr, only, markdown);
    } catch (const mca::ConfigError& e) {
      std::cerr << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "mca modules: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "mca: unknown command '" << cmd << "'\n" << kUsage;
  return 2;
}
