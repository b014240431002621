// Shared by the protocol-layer tests: the probe part (built, not started) and the protocol's
// view of it, recording the sets and values that reached the part.
#pragma once
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "client_protocol.h"
#include "live_support.h"
#include "parameters.h"

namespace mca::test {

using mca::live::ParamTable;
using mca::live::ProtocolContext;
using mca::live::StatusLevel;

inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

inline bool is_error(const json& j) {
  return j.value("op", "") == "status" && j.value("level", -1) == int(StatusLevel::kError);
}

// The probe part (built, not started: the part takes sets at once) and the protocol's view of
// it, with the sets and values that reached the part.
struct Server {
  std::unique_ptr<Part> part = probe_part();
  std::vector<Channel> channels = part_channels(*part);
  ParamTable params;
  ProtocolContext ctx;
  std::vector<std::pair<std::string, std::string>> sets;
  std::vector<std::pair<std::string, double>> values;

  explicit Server(bool writes) {
    params.add_part(*part);
    ctx.channels = &channels;
    for (size_t i = 0; i < channels.size(); ++i) ctx.channel_by_id[channels[i].id] = i;
    ctx.params = &params;
    ctx.allow_writes = writes;
    ctx.set_parameter = [this](const std::string& n, const std::string& t) {
      sets.emplace_back(n, t);
      return part->set_parameter(n, t);
    };
    ctx.set_value = [this](const std::string& p, double v) {
      values.emplace_back(p, v);
      return part->set_value(p, v);
    };
  }
  size_t index(const std::string& topic) const {
    for (size_t i = 0; i < channels.size(); ++i)
      if (channels[i].topic == topic) return i;
    ADD_FAILURE() << "no channel " << topic;
    return 0;
  }
  uint32_t id(const std::string& topic) const { return channels[index(topic)].id; }
  LiveProbe& probe() { return static_cast<LiveProbe&>(part->get("g.m")); }
};

}  // namespace mca::test
