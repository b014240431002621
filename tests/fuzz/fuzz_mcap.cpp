// Fuzz target: the MCAP reader (mca/mcap.h) as `mca mcap info` uses it - open, every message,
// the metadata - and `mca mcap recover`, whose output must then read cleanly. Only
// mca::mcap::Error is expected.
#include "fuzz_util.h"
#include "mca/mcap.h"

namespace mcap = mca::mcap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mca::fuzz::write_input("in.mcap", data, size);
  const std::string out = mca::fuzz::work_dir() + "/recovered.mcap";
  try {
    mcap::Reader r(path);
    uint64_t n = 0;
    r.read_messages([&](const mcap::Message& m) {
      if (!r.channels.count(m.channel_id)) mca::fuzz::broken("mcap", "a message of an undefined channel was returned");
      ++n;
      return true;
    });
    r.metadata();
  } catch (const mcap::Error&) {
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("mcap", &e);
  } catch (...) {
    mca::fuzz::unexpected("mcap", nullptr);
  }
  uint64_t recovered = 0;
  try {
    recovered = mcap::recover(path, out, mcap::Compression::kLz4).messages;
  } catch (const mcap::Error&) {
    return 0;  // not an MCAP file at all
  } catch (const std::exception& e) {
    mca::fuzz::unexpected("mcap", &e);
  }
  try {  // what recover writes is complete and holds what it says
    mcap::Reader r(out);
    uint64_t n = 0;
    r.read_messages([&](const mcap::Message&) {
      ++n;
      return true;
    });
    if (n != recovered) mca::fuzz::broken("mcap", "the recovered file holds another number of messages than recover said");
  } catch (const std::exception& e) {
    mca::fuzz::broken("mcap", std::string("the recovered file does not read: ") + e.what());
  }
  return 0;
}
