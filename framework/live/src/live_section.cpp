// The `live:` config section: {port, bind, allow_writes, rate_hz, queue_mib, max_clients,
// enabled}, or `live: PORT`, or `live: true|false`. Checked here; the part runner starts the
// server (mca/live_server.h).
#include <arpa/inet.h>
#include <netinet/in.h>

#include "live_limits.h"
#include "mca/config_section.h"
#include "mca/live_config.h"
#include "mca/parameter.h"

namespace mca {
namespace {

void parse_live(Part& part, const ConfigNode& r) {
  LiveConfig& c = live_config(part);
  if (c.where.known()) throw ConfigError(r.where(), "'live' is given twice (first at " + c.where.str() + "); give it once");
  c.where = r.where();
  if (r.is_scalar()) {
    if (Result<ParamValue> pv = parse_param_text(ParamKind::kBool, r.scalar("live"))) {
      c.enabled = pv->b;
      return;
    }
    c.enabled = true;
    c.port = int(r.integer("live (a port)", 0, 65535));
    return;
  }
  r.expect_map("'live'");
  r.check_keys({"port", "bind", "allow_writes", "rate_hz", "queue_mib", "max_clients", "enabled"}, "'live'");
  for (const auto& e : r.entries()) c.where_of[e.key] = e.value.where();
  c.enabled = true;
  if (ConfigNode v = r["enabled"]) c.enabled = v.boolean("live.enabled");
  if (ConfigNode v = r["allow_writes"]) c.allow_writes = v.boolean("live.allow_writes");
  if (ConfigNode v = r["port"]) c.port = int(v.integer("live.port", 0, 65535));
  if (ConfigNode v = r["max_clients"]) c.max_clients = int(v.integer("live.max_clients", 1, live::kMaxClientsLimit));
  if (ConfigNode v = r["bind"]) {
    c.bind = v.scalar("live.bind");
    unsigned char addr[sizeof(in6_addr)];
    if (inet_pton(AF_INET, c.bind.c_str(), addr) != 1 && inet_pton(AF_INET6, c.bind.c_str(), addr) != 1) {
      const bool with_port = c.bind.find('.') != std::string::npos && c.bind.find(':') != std::string::npos;
      throw ConfigError(v.where(), "live.bind '" + c.bind + "' must be a numeric IPv4 or IPv6 address, like 127.0.0.1, 0.0.0.0 or ::1" +
                                       (with_port ? " (without a port: give the port as live.port)" : ""));
    }
  }
  if (ConfigNode v = r["rate_hz"]) c.rate_hz = v.number("live.rate_hz", live::kMinRateHz, live::kMaxRateHz);
  constexpr double kMinQueueMib = double(live::kMinSendQueueBytes) / live::kBytesPerMib;
  if (ConfigNode v = r["queue_mib"]) c.queue_mib = v.number("live.queue_mib", kMinQueueMib, live::kMaxQueueMib);
}

ConfigSection live_section() {
  return {"live", "mcakit::live", ConfigSection::Stage::kBeforeGroups, &parse_live, nullptr};
}

}  // namespace

const LiveConfig& live_config(const Part& part) {
  static const LiveConfig none;
  return part.extension_or(none);
}

MCA_REGISTER_CONFIG_SECTION(live_section())

}  // namespace mca
