// The live server's protocol layer alone, without a socket: client frames read into ops and
// status levels, the replies and effects of each request, malformed input and the limits.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "client_protocol.h"
#include "live_limits.h"
#include "live_support.h"
#include "protocol_support.h"
#include "mca/channels.h"

using namespace mca;
using namespace mca::live;
using mca::test::LiveProbe;
using mca::test::probe_part;
using mca::test::Server;
using mca::test::has;
using mca::test::is_error;

namespace {

std::string frame(uint32_t channel, const std::string& payload) {
  std::string b(kClientMessageDataHeaderBytes, '\0');
  b[0] = char(kClientMessageData);
  put_u32(reinterpret_cast<unsigned char*>(&b[1]), channel);
  return b + payload;
}

std::string nested(int depth) { return std::string(size_t(depth), '[') + std::string(size_t(depth), ']'); }

}  // namespace

TEST(LiveProtocol, EveryOpIsReadIntoItsEnum) {
  const std::pair<const char*, Op> ops[] = {{"subscribe", Op::kSubscribe},
                                            {"unsubscribe", Op::kUnsubscribe},
                                            {"getParameters", Op::kGetParameters},
                                            {"setParameters", Op::kSetParameters},
                                            {"subscribeParameterUpdates", Op::kSubscribeParameterUpdates},
                                            {"unsubscribeParameterUpdates", Op::kUnsubscribeParameterUpdates},
                                            {"advertise", Op::kAdvertise},
                                            {"unadvertise", Op::kUnadvertise}};
  for (const auto& [name, op] : ops) {
    Request r = parse_request(std::string("{\"op\":\"") + name + "\",\"x\":[1,2]}");
    ASSERT_TRUE(r.ok()) << name << ": " << r.error;
    EXPECT_EQ(r.op, op) << name;
    EXPECT_EQ(r.body["x"], json::array({1, 2})) << name;
  }
}

TEST(LiveProtocol, MalformedTextFramesSayWhatIsWrong) {
  EXPECT_TRUE(has(parse_request("{\"op\":").error, "not JSON"));
  EXPECT_TRUE(has(parse_request("").error, "not JSON"));
  EXPECT_TRUE(has(parse_request("[1,2]").error, "expected a JSON object"));
  EXPECT_TRUE(has(parse_request("\"subscribe\"").error, "expected a JSON object"));
  EXPECT_TRUE(has(parse_request("{}").error, "no \"op\" string"));
  EXPECT_TRUE(has(parse_request("{\"op\":7}").error, "no \"op\" string"));
  const std::string unknown = parse_request("{\"op\":\"Subscribe\"}").error;
  EXPECT_TRUE(has(unknown, "unknown op 'Subscribe'")) << unknown;
  EXPECT_TRUE(has(unknown, "subscribe, unsubscribe, getParameters")) << unknown;  // what it knows
}

TEST(LiveProtocol, NestingIsRefusedBeyondTheLimitBeforeParsing) {
  EXPECT_TRUE(json_too_deep(nested(kMaxJsonDepth + 1)));
  EXPECT_FALSE(json_too_deep(nested(kMaxJsonDepth)));
  EXPECT_FALSE(json_too_deep("\"" + std::string(100, '[') + "\""));  // brackets in a string
  EXPECT_FALSE(json_too_deep("\"\\\"" + std::string(100, '{') + "\""));  // after an escaped quote
  // the op object itself is one level
  Request ok = parse_request("{\"op\":\"subscribe\",\"x\":" + nested(kMaxJsonDepth - 1) + "}");
  EXPECT_TRUE(ok.ok()) << ok.error;
  Request deep = parse_request("{\"op\":\"subscribe\",\"x\":" + nested(kMaxJsonDepth) + "}");
  EXPECT_TRUE(has(deep.error, "nested deeper than " + std::to_string(kMaxJsonDepth))) << deep.error;
  // a million brackets: refused, not parsed
  EXPECT_TRUE(has(parse_request(nested(1000000)).error, "nested deeper"));
}

TEST(LiveProtocol, EchoedInputIsClipped) {
  const std::string op(500, 'q');
  const std::string e = parse_request("{\"op\":\"" + op + "\"}").error;
  EXPECT_TRUE(has(e, "'" + std::string(kEchoKey, 'q') + "'")) << e;
  EXPECT_FALSE(has(e, std::string(kEchoKey + 1, 'q'))) << e;
  Server s(true);
  ClientProtocol c(s.ctx);
  const std::string name(1000, 'n');
  Outcome o = c.on_text("{\"op\":\"getParameters\",\"parameterNames\":[\"" + name + "\"]}");
  ASSERT_EQ(o.replies.size(), 2u);  // the refusal, then the (empty) answer
  const std::string m = o.replies[0]["message"];
  EXPECT_TRUE(has(m, "'" + std::string(kEchoName, 'n') + "'")) << m;
  EXPECT_FALSE(has(m, std::string(kEchoName + 1, 'n')));
  o = c.on_text("{\"op\":\"unsubscribe\",\"subscriptionIds\":[\"" + std::string(200, 'i') + "\"]}");
  ASSERT_EQ(o.replies.size(), 1u);
  const std::string u = o.replies[0]["message"];
  EXPECT_TRUE(has(u, "unknown subscription id")) << u;
  EXPECT_LE(u.size(), std::string("unsubscribe: unknown subscription id ").size() + kEchoValue);
}

TEST(LiveProtocol, StatusMessagesCarryTheLevelAndTheId) {
  json e = status_message(StatusLevel::kError, "no", "req-1");
  EXPECT_EQ(e, json({{"op", "status"}, {"level", 2}, {"message", "no"}, {"id", "req-1"}}));
  json w = status_message(StatusLevel::kWarning, "slow");
  EXPECT_EQ(w["level"], 1);
  EXPECT_FALSE(w.contains("id"));
  EXPECT_EQ(status_message(StatusLevel::kInfo, "hi")["level"], 0);
}

TEST(LiveProtocol, BadTextFramesGetOneErrorStatusAndChangeNothing) {
  Server s(true);
  ClientProtocol c(s.ctx);
  for (const char* bad : {"not json", "[]", "{\"op\":1}", "{\"op\":\"fly\"}", "{\"op\":\"subscribe\"}",
                          "{\"op\":\"subscribe\",\"subscriptions\":{}}", "{\"op\":\"unsubscribe\",\"subscriptionIds\":3}",
                          "{\"op\":\"getParameters\",\"parameterNames\":\"g.m.gain\"}",
                          "{\"op\":\"advertise\",\"channels\":5}", "{\"op\":\"unadvertise\"}"}) {
    Outcome o = c.on_text(bad);
    ASSERT_EQ(o.replies.size(), 1u) << bad;
    EXPECT_TRUE(is_error(o.replies[0])) << bad << ": " << o.replies[0].dump();
    EXPECT_TRUE(o.subscribed.empty() && o.unsubscribed.empty() && o.changed.empty()) << bad;
  }
  EXPECT_EQ(c.subscription_count(), 0u);
  EXPECT_TRUE(s.sets.empty());
}

TEST(LiveProtocol, SubscribeCountsEachGoodSubscriptionAndRefusesTheRest) {
  Server s(false);
  ClientProtocol c(s.ctx);
  const uint32_t so = s.id("/g/m/so"), si = s.id("/g/m/si");
  Outcome o = c.on_text(json{{"op", "subscribe"},
                             {"subscriptions", json::array({{{"id", 1}, {"channelId", so}},
                                                            {{"id", 2}, {"channelId", so}},
                                                            {{"id", 3}, {"channelId", si}},
                                                            {{"id", 1}, {"channelId", si}},       // id in use
                                                            {{"id", 4}, {"channelId", 999}},      // no such channel
                                                            {{"id", -1}, {"channelId", so}},      // negative
                                                            {{"id", 4294967296LL}, {"channelId", so}},  // 2^32
                                                            {{"id", "5"}, {"channelId", so}},     // a string
                                                            {{"channelId", so}}})}}                 // no id
                            .dump());
  EXPECT_EQ(o.subscribed, (std::vector<size_t>{s.index("/g/m/so"), s.index("/g/m/so"), s.index("/g/m/si")}));
  ASSERT_EQ(o.replies.size(), 1u);  // one status for the request, every problem counted
  EXPECT_TRUE(is_error(o.replies[0])) << o.replies[0].dump();
  const std::string m = o.replies[0]["message"];
  EXPECT_TRUE(has(m, "6 problems")) << m;
  EXPECT_TRUE(has(m, "subscription id 1 is already in use; subscribe: unknown channel id 999")) << m;
  EXPECT_TRUE(has(m, "and 1 more")) << m;
  EXPECT_EQ(c.subscriptions().at(s.index("/g/m/so")), (std::vector<uint32_t>{1, 2}));
  // unsubscribe: one good, one unknown
  o = c.on_text(R"({"op":"unsubscribe","subscriptionIds":[2,77]})");
  EXPECT_EQ(o.unsubscribed, (std::vector<size_t>{s.index("/g/m/so")}));
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "unknown subscription id 77"));
  // the client leaves: its remaining subscriptions, one channel each
  std::vector<size_t> left = c.unsubscribe_all();
  std::sort(left.begin(), left.end());
  std::vector<size_t> want{s.index("/g/m/so"), s.index("/g/m/si")};
  std::sort(want.begin(), want.end());
  EXPECT_EQ(left, want);
  EXPECT_TRUE(c.subscriptions().empty());
}

TEST(LiveProtocol, SubscriptionsStopAtTheLimit) {
  Server s(false);
  ClientProtocol c(s.ctx);
  json subs = json::array();
  for (size_t i = 0; i < kMaxSubscriptions + 5; ++i) subs.push_back({{"id", i}, {"channelId", s.id("/g/m/so")}});
  Outcome o = c.on_text(json{{"op", "subscribe"}, {"subscriptions", subs}}.dump());
  EXPECT_EQ(o.subscribed.size(), kMaxSubscriptions);
  ASSERT_EQ(o.replies.size(), 1u);  // said once, the rest not tried
  EXPECT_TRUE(has(o.replies[0]["message"], "at most " + std::to_string(kMaxSubscriptions)));
  EXPECT_EQ(c.subscription_count(), kMaxSubscriptions);
}

TEST(LiveProtocol, GetParametersAnswersWithTheRequestsId) {
  Server s(false);
  ClientProtocol c(s.ctx);
  Outcome o = c.on_text(R"({"op":"getParameters","id":"q7"})");
  ASSERT_EQ(o.replies.size(), 1u);
  const json& a = o.replies[0];
  EXPECT_EQ(a["op"], "parameterValues");
  EXPECT_EQ(a["id"], "q7");
  std::map<std::string, json> by;
  for (const json& p : a["parameters"]) by[p["name"]] = p;
  EXPECT_EQ(by.size(), 5u);
  EXPECT_EQ(by["g.m.gain"], json({{"name", "g.m.gain"}, {"value", 1.0}, {"type", "float64"}}));
  EXPECT_EQ(by["g.m.count"], json({{"name", "g.m.count"}, {"value", 3}}));
  EXPECT_EQ(by["g.m.label"]["value"], "probe");
  // by name, with an unknown one said and skipped
  o = c.on_text(R"({"op":"getParameters","parameterNames":["g.m.flag","g.m.nope"]})");
  ASSERT_EQ(o.replies.size(), 2u);
  EXPECT_TRUE(has(o.replies[0]["message"], "unknown parameter 'g.m.nope'"));
  EXPECT_EQ(o.replies[1]["parameters"], json::array({{{"name", "g.m.flag"}, {"value", false}}}));
  EXPECT_FALSE(o.replies[1].contains("id"));
}

TEST(LiveProtocol, WritesOffRefusesSetsAndPublishing) {
  Server s(false);
  ClientProtocol c(s.ctx);
  Outcome o = c.on_text(R"({"op":"setParameters","id":"a","parameters":[{"name":"g.m.gain","value":2}]})");
  ASSERT_EQ(o.replies.size(), 2u);
  EXPECT_TRUE(is_error(o.replies[0]));
  EXPECT_TRUE(has(o.replies[0]["message"], "allow_writes"));
  EXPECT_EQ(o.replies[1]["parameters"], json::array());  // the answer: nothing changed
  o = c.on_text(R"({"op":"setParameters","parameters":[{"name":"g.m.gain","value":2}]})");
  EXPECT_EQ(o.replies.size(), 1u);  // no id, no answer
  o = c.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"/g/m/ci","encoding":"json"}]})");
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "allow_writes"));
  EXPECT_TRUE(c.client_channels().empty());
  o = c.on_binary(frame(1, R"({"offset":1})"));
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "client publishing is off"));
  EXPECT_TRUE(s.sets.empty());
  EXPECT_TRUE(s.values.empty());
}

TEST(LiveProtocol, ParameterSubscriptionsByNameOrAll) {
  Server s(false);
  ClientProtocol c(s.ctx);
  EXPECT_FALSE(c.wants_parameter("g.m.gain"));
  EXPECT_TRUE(c.on_text(R"({"op":"subscribeParameterUpdates","parameterNames":["g.m.gain"]})").replies.empty());
  EXPECT_TRUE(c.wants_parameter("g.m.gain"));
  EXPECT_FALSE(c.wants_parameter("g.m.count"));
  c.on_text(R"({"op":"subscribeParameterUpdates"})");
  EXPECT_TRUE(c.wants_parameter("g.m.count"));
  c.on_text(R"({"op":"unsubscribeParameterUpdates","parameterNames":[]})");
  EXPECT_FALSE(c.wants_parameter("g.m.count"));
  EXPECT_FALSE(c.wants_parameter("g.m.gain"));
  Outcome o = c.on_text(R"({"op":"subscribeParameterUpdates","parameterNames":["g.m.gain", 3]})");
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "must be an array of strings"));
}

TEST(LiveProtocol, ClientPublishingReachesOnlyInputElements) {
  Server s(true);
  ClientProtocol c(s.ctx);
  Outcome o = c.on_text(R"({"op":"advertise","channels":[
      {"id":1,"topic":"/g/m/ci","encoding":"json"}, {"id":2,"topic":"/g/m/so"}, {"id":3,"topic":"/nowhere"},
      {"id":4,"topic":"/g/m/si","encoding":"cdr"}, {"id":5,"topic":"/g/m/si"}]})");
  ASSERT_EQ(o.replies.size(), 1u);  // one status for the request's three problems
  const std::string m = o.replies[0]["message"];
  EXPECT_TRUE(has(m, "3 problems")) << m;
  EXPECT_TRUE(has(m, "inputs of a module only")) << m;
  EXPECT_TRUE(has(m, "not '/nowhere'")) << m;
  EXPECT_TRUE(has(m, "only the \"json\" encoding")) << m;
  EXPECT_EQ(c.client_channels().size(), 2u);
  o = c.on_binary(frame(1, R"({"offset":5})"));
  EXPECT_TRUE(o.replies.empty()) << o.replies[0].dump();
  o = c.on_binary(frame(5, R"({"x":-2.5,"y":1})"));
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "message data on '/g/m/si': no element 'y'; elements: x"));
  o = c.on_binary(frame(1, R"({"offset":"7"})"));
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "element 'offset' needs a number, not a string"));
  EXPECT_EQ(s.values, (std::vector<std::pair<std::string, double>>{{"g.m.ci.offset", 5.0}, {"g.m.si.x", -2.5}}));
  EXPECT_DOUBLE_EQ(s.probe().offset(), 5.0);
  // unadvertised: gone
  o = c.on_text(R"({"op":"unadvertise","channelIds":[1, 9]})");
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "unknown client channel 9"));
  o = c.on_binary(frame(1, R"({"offset":6})"));
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "unknown client channel 1 (advertise it first)"));
  EXPECT_EQ(s.values.size(), 2u);
}

TEST(LiveProtocol, MalformedBinaryFramesGetAnErrorStatus) {
  Server s(true);
  ClientProtocol c(s.ctx);
  c.on_text(R"({"op":"advertise","channels":[{"id":1,"topic":"/g/m/ci"}]})");
  const std::pair<std::string, const char*> bad[] = {
      {"", "empty binary frame"},
      {std::string("\x02\x01\x00\x00\x00{}", 7), "unknown binary opcode 2"},
      {std::string("\x01\x01\x00", 3), "shorter than its 5-byte header"},
      {frame(1, "{\"offset\":"), "expected a JSON object"},
      {frame(1, "[1]"), "expected a JSON object"},
      {frame(1, "{\"offset\":" + nested(kMaxJsonDepth + 1) + "}"), "nested too deeply"},
  };
  for (const auto& [b, want] : bad) {
    Outcome o = c.on_binary(b);
    ASSERT_EQ(o.replies.size(), 1u) << want;
    EXPECT_TRUE(is_error(o.replies[0]));
    EXPECT_TRUE(has(o.replies[0]["message"], want)) << o.replies[0].dump();
  }
  EXPECT_TRUE(s.values.empty());
}

TEST(LiveProtocol, ClientChannelsStopAtTheLimit) {
  Server s(true);
  ClientProtocol c(s.ctx);
  json chans = json::array();
  for (size_t i = 0; i < kMaxClientChannels + 3; ++i) chans.push_back({{"id", i}, {"topic", "/g/m/ci"}});
  Outcome o = c.on_text(json{{"op", "advertise"}, {"channels", chans}}.dump());
  EXPECT_EQ(c.client_channels().size(), kMaxClientChannels);
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(has(o.replies[0]["message"], "at most " + std::to_string(kMaxClientChannels) + " client channels"));
  // re-advertising a known id still works at the limit
  o = c.on_text(R"({"op":"advertise","channels":[{"id":0,"topic":"/g/m/si"}]})");
  EXPECT_TRUE(o.replies.empty());
  EXPECT_EQ(c.client_channels().at(0), s.index("/g/m/si"));
}

TEST(LiveProtocol, AnExceptionInTheServerIsSaidAndKeepsWhatWasDone) {
  Server s(true);
  s.ctx.set_parameter = [](const std::string&, const std::string&) -> Status { throw std::runtime_error("boom"); };
  ClientProtocol c(s.ctx);
  Outcome o = c.on_text(R"({"op":"setParameters","id":1,"parameters":[{"name":"g.m.gain","value":2}]})");
  ASSERT_EQ(o.replies.size(), 1u);
  EXPECT_TRUE(is_error(o.replies[0]));
  EXPECT_TRUE(has(o.replies[0]["message"], "internal error handling the request: boom"));
  EXPECT_TRUE(o.changed.empty());
}

TEST(LiveProtocol, ServerInfoAndAdvertiseDescribeTheServer) {
  Server s(true);
  LiveConfig cfg;
  cfg.allow_writes = true;
  cfg.rate_hz = 25;
  json info = server_info_message("probe", true, cfg, "42-1");
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "probe");
  EXPECT_EQ(info["capabilities"], json::array({"parameters", "parametersSubscribe", "time", "clientPublish"}));
  EXPECT_EQ(info["metadata"]["clock"], "simulated");
  EXPECT_EQ(info["metadata"]["rate_hz"], "25");
  EXPECT_EQ(info["sessionId"], "42-1");
  cfg.allow_writes = false;
  EXPECT_EQ(server_info_message("p", false, cfg, "x")["capabilities"].size(), 3u);
  json adv = advertise_message(s.channels);
  ASSERT_EQ(adv["channels"].size(), s.channels.size());
  const json& so = adv["channels"][s.index("/g/m/so")];
  EXPECT_EQ(so["topic"], "/g/m/so");
  EXPECT_EQ(so["id"], s.id("/g/m/so"));
  EXPECT_EQ(so["encoding"], "json");
  EXPECT_EQ(so["schemaEncoding"], "jsonschema");
  EXPECT_TRUE(json::parse(so["schema"].get<std::string>()).is_object());
}

TEST(LiveProtocol, ClientValuesKeepTheProtocolsTypes) {
  EXPECT_EQ(LiveValue(3.5).kind(), LiveValue::Kind::kDouble);
  EXPECT_EQ(LiveValue(3.5).json_text(), "3.5");
  EXPECT_EQ(LiveValue(7).kind(), LiveValue::Kind::kInt);
  EXPECT_EQ(LiveValue(7).json_text(), "7");
  EXPECT_NE(LiveValue(7), LiveValue(7.0));  // as the server tells a whole number from a number
  EXPECT_DOUBLE_EQ(LiveValue(7).as_double(), 7.0);
  EXPECT_EQ(LiveValue(true).json_text(), "true");
  EXPECT_EQ(LiveValue("say \"hi\"").json_text(), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(LiveValue().json_text(), "null");
  EXPECT_EQ(LiveValue(uint64_t(1) << 63).kind(), LiveValue::Kind::kDouble);  // beyond int64
  EXPECT_EQ(LiveValue::from_json("7"), LiveValue(7));
  EXPECT_EQ(LiveValue::from_json("7.0"), LiveValue(7.0));
  EXPECT_EQ(LiveValue::from_json("\"x\""), LiveValue("x"));
  const LiveValue list = LiveValue::from_json("[1, {\"a\": 2}]");
  EXPECT_EQ(list.kind(), LiveValue::Kind::kOther);
  EXPECT_EQ(list.json_text(), "[1,{\"a\":2}]");
  EXPECT_EQ(list, LiveValue::from_json("[1,{\"a\":2}]"));
  EXPECT_THROW(LiveValue::from_json("{"), std::invalid_argument);
}
