// mcakit::dds built without Cyclone DDS (-DMCAKIT_DDS=OFF): the `remote:` section is still
// known, so that a config that asks for remote edges is told why it cannot have them, at
// the line that asks.
#include "mca/config_section.h"

namespace mca {
namespace {

ConfigSection remote_stub_section() {
  ConfigSection s;
  s.key = "remote";
  s.library = "mcakit::dds (built without Cyclone DDS)";
  s.stage = ConfigSection::Stage::kAfterGroups;
  s.parse = [](Part&, const ConfigNode& value) {
    throw ConfigError(value.where(), "remote: needs mcakit::dds, which this build leaves out (built without Cyclone "
                                     "DDS; configure with -DMCAKIT_DDS=ON and cyclonedds-dev installed)");
  };
  return s;
}

}  // namespace

MCA_REGISTER_CONFIG_SECTION(remote_stub_section())

}  // namespace mca
