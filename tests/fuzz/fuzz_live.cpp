// Fuzz target: the live server's protocol handler (ClientProtocol) with the client frames of
// one connection. The input is a sequence of frames separated by "\n\x01\n"; a frame whose
// first byte is 'B' is the rest as a binary frame, any other is a text frame. Expected: every
// frame handled (a status, an answer, or nothing), never more than one status per frame, no
// exception out of the handler.
#include <memory>
#include <string>

#include "client_protocol.h"
#include "fuzz_util.h"
#include "mca/channels.h"
#include "mca/part.h"
#include "parameters.h"

namespace {

class Probe : public mca::Module {
 public:
  mca::SiElement x{this, "x"};
  mca::SoElement value{this, "value", "mm"};
  mca::Parameter<double> gain{this, "gain", 1.0, mca::ParamInfo().range(0, 10).runtime()};
  mca::Parameter<int> count{this, "count", 3, mca::ParamInfo().range(0, 100).runtime()};
  mca::Parameter<bool> flag{this, "flag", false, mca::ParamInfo().runtime()};
  mca::Parameter<std::string> label{this, "label", "probe", mca::ParamInfo().runtime()};
  mca::Parameter<int> size{this, "size", 4, mca::ParamInfo()};
  void sense() override { value.set(gain() * x()); }
};

// The part (built, not started) and the protocol's view of it, made once.
struct World {
  std::unique_ptr<mca::Part> part = std::make_unique<mca::Part>("fuzz");
  std::vector<mca::Channel> channels;
  mca::live::ParamTable params;
  mca::live::ProtocolContext ctx;
  World() {
    part->add_loop("l", mca::LoopConfig{std::chrono::milliseconds(10)});
    part->add_group("g", "l").add<Probe>("m");
    part->build();
    channels = mca::part_channels(*part);
    params.add_part(*part);
    ctx.channels = &channels;
    for (size_t i = 0; i < channels.size(); ++i) ctx.channel_by_id[channels[i].id] = i;
    ctx.params = &params;
    ctx.allow_writes = true;
    ctx.set_parameter = [this](const std::string& n, const std::string& t) { return part->set_parameter(n, t); };
    ctx.set_value = [this](const std::string& p, double v) { return part->set_value(p, v); };
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static World w;
  mca::live::ClientProtocol c(w.ctx);
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::string sep = "\n\x01\n";
  for (size_t from = 0; from <= input.size();) {
    size_t end = input.find(sep, from);
    if (end == std::string::npos) end = input.size();
    const std::string frame = input.substr(from, end - from);
    try {
      const bool binary = !frame.empty() && frame[0] == 'B';
      mca::live::Outcome o = binary ? c.on_binary(frame.substr(1)) : c.on_text(frame);
      size_t statuses = 0;
      for (const auto& r : o.replies) statuses += r.value("op", "") == "status";
      if (statuses > 1) mca::fuzz::broken("live", "one frame got " + std::to_string(statuses) + " statuses");
      if (o.replies.size() > 2) mca::fuzz::broken("live", "one frame got " + std::to_string(o.replies.size()) + " replies");
    } catch (const std::exception& e) {
      mca::fuzz::unexpected("live", &e);
    } catch (...) {
      mca::fuzz::unexpected("live", nullptr);
    }
    from = end + sep.size();
  }
  c.unsubscribe_all();
  return 0;
}
