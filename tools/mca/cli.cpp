#include <boost/program_options.hpp>
#include <iostream>

#include "commands.h"
#include "mca/error.h"

namespace po = boost::program_options;

namespace mca::tool {

bool parse_args(int argc, char** argv, const po::options_description& opts, const char* positional_name,
                std::string* positional, po::variables_map& vm, const std::string& cmd) {
  po::options_description all;
  all.add(opts);
  po::options_description hidden;
  po::positional_options_description pos;
  if (positional_name) {
    hidden.add_options()(positional_name, po::value(positional));
    all.add(hidden);
    pos.add(positional_name, 1);
  }
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(pos).run(), vm);
    po::notify(vm);
    return true;
  } catch (const std::exception& e) {  // po::error and anything else the parser throws: a usage error
    std::cerr << cmd << ": " << e.what() << "\n(see " << cmd << " --help)\n";
    return false;
  }
}

int guarded(const std::string& cmd, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << cmd << ": " << e.what() << "\n";
  }
  return 1;
}

}  // namespace mca::tool
