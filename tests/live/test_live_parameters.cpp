// The protocol's parameter requests alone, without a socket: one status per request however
// many problems it has, batches set whole or refused whole and bounded, numbers beyond a
// double said as such.
#include <gtest/gtest.h>

#include "client_protocol.h"
#include "live_limits.h"
#include "protocol_support.h"

using namespace mca;
using namespace mca::live;
using namespace mca::test;

TEST(LiveProtocol, SetParametersBatchIsRefusedWholeWithOneStatusCarryingTheId) {
  Server s(true);
  ClientProtocol c(s.ctx);
  Outcome o = c.on_text(R"({"op":"setParameters","id":7,"parameters":[
      {"name":"g.m.gain","value":2.5}, {"name":"g.m.size","value":5}, {"name":"g.m.count","value":2.5},
      {"name":"g.m.count","value":4.0}, {"name":"g.m.flag","value":1}, {"name":"g.m.gain","value":null},
      {"name":"g.m.gain","value":11}, {"value":1}, {"name":"g.m.label","value":"x"}]})");
  ASSERT_EQ(o.replies.size(), 2u);  // one status for the six refusals, then the answer
  ASSERT_TRUE(is_error(o.replies[0])) << o.replies[0].dump();
  EXPECT_EQ(o.replies[0]["id"], 7);
  const std::string m = o.replies[0]["message"];
  EXPECT_TRUE(has(m, "6 problems")) << m;
  EXPECT_TRUE(has(m, "static")) << m;
  EXPECT_TRUE(has(m, "give a whole number, not a number")) << m;
  EXPECT_TRUE(has(m, "give true or false, not a number")) << m;
  EXPECT_TRUE(has(m, "cannot be unset")) << m;
  EXPECT_TRUE(has(m, "10")) << m;  // the range check
  EXPECT_TRUE(has(m, "and 1 more")) << m;
  EXPECT_TRUE(has(m, "nothing was set")) << m;
  EXPECT_EQ(o.replies[1]["op"], "parameterValues");
  EXPECT_EQ(o.replies[1]["id"], 7);
  EXPECT_TRUE(o.replies[1]["parameters"].empty());
  EXPECT_TRUE(o.changed.empty());
  EXPECT_TRUE(s.sets.empty()) << "a refused batch reached the part";
  EXPECT_DOUBLE_EQ(s.probe().gain(), 1.0);
}

TEST(LiveProtocol, SetParametersAppliesAGoodBatchWhole) {
  Server s(true);
  ClientProtocol c(s.ctx);
  Outcome o = c.on_text(R"({"op":"setParameters","id":7,"parameters":[
      {"name":"g.m.gain","value":2.5}, {"name":"g.m.count","value":4.0}, {"name":"g.m.label","value":"x"}]})");
  ASSERT_EQ(o.replies.size(), 1u);
  const json& answer = o.replies[0];
  EXPECT_EQ(answer["op"], "parameterValues");
  EXPECT_EQ(answer["id"], 7);
  EXPECT_EQ(answer["parameters"], json::array({{{"name", "g.m.gain"}, {"value", 2.5}, {"type", "float64"}},
                                               {{"name", "g.m.count"}, {"value", 4}},
                                               {{"name", "g.m.label"}, {"value", "x"}}}));
  EXPECT_EQ(o.changed.size(), 3u);
  EXPECT_DOUBLE_EQ(s.probe().gain(), 2.5);
  EXPECT_EQ(s.probe().count(), 4);
  EXPECT_EQ(s.probe().label(), "x");
  EXPECT_EQ(s.sets, (std::vector<std::pair<std::string, std::string>>{
                        {"g.m.gain", "2.5"}, {"g.m.count", "4"}, {"g.m.label", "x"}}));
  // the answer's values are the server's own copies from now on
  o = c.on_text(R"({"op":"getParameters","parameterNames":["g.m.gain"]})");
  EXPECT_EQ(o.replies.at(0)["parameters"][0]["value"], 2.5);
  // one value out of range: a status naming the limit, nothing set
  o = c.on_text(R"({"op":"setParameters","parameters":[{"name":"g.m.gain","value":11}]})");
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "10")) << o.replies[0].dump();
  EXPECT_EQ(s.sets.size(), 3u);
}

TEST(LiveProtocol, SetParametersBatchSizeIsBounded) {
  Server s(true);
  ClientProtocol c(s.ctx);
  json ps = json::array();
  for (size_t i = 0; i <= kMaxSetParameters; ++i) ps.push_back({{"name", "g.m.gain"}, {"value", 2}});
  Outcome o = c.on_text(json{{"op", "setParameters"}, {"parameters", ps}}.dump());
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "at most " + std::to_string(kMaxSetParameters))) << o.replies[0].dump();
  EXPECT_TRUE(s.sets.empty());
  ps.erase(ps.begin());  // at the limit: set
  o = c.on_text(json{{"op", "setParameters"}, {"parameters", ps}}.dump());
  EXPECT_EQ(s.sets.size(), kMaxSetParameters);
}

TEST(LiveProtocol, ManyUnknownParameterNamesGetOneCountedStatus) {
  Server s(false);
  ClientProtocol c(s.ctx);
  json names = json::array({"g.m.gain"});
  for (int i = 0; i < 50000; ++i) names.push_back("nope" + std::to_string(i));
  for (const char* op : {"getParameters", "subscribeParameterUpdates"}) {
    Outcome o = c.on_text(json{{"op", op}, {"parameterNames", names}}.dump());
    ASSERT_LE(o.replies.size(), 2u) << op;
    ASSERT_TRUE(is_error(o.replies[0])) << op;
    const std::string m = o.replies[0]["message"];
    EXPECT_TRUE(has(m, "50000 unknown parameters: 'nope0', 'nope1'")) << m;
    EXPECT_TRUE(has(m, "and 49995 more")) << m;
    EXPECT_LT(m.size(), 1000u);
  }
}

TEST(LiveProtocol, ANumberBeyondADoubleIsSaidToBeOutOfRange) {
  const std::string e = parse_request(R"({"op":"setParameters","parameters":[{"name":"g.m.gain","value":1e999}]})").error;
  EXPECT_TRUE(has(e, "number out of range")) << e;
  EXPECT_TRUE(has(parse_request("{op: 1}").error, "not JSON"));
}

