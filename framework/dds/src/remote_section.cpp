// The `remote:` config section: {domain, publish: [...], subscribe: [...]} (mca/remote.h).
// Subscriptions become modules in the group of their target (or of `group:`), so the section
// is read after the groups; everything else is checked against the built part
// (check_remote).
#include <cctype>
#include <cstdlib>

#include "mca/channel.h"
#include "mca/config_section.h"
#include "mca/parameter.h"
#include "mca/remote.h"

namespace mca {
namespace {

const std::string kPublish = "remote.publish entry";
const std::string kSubscribe = "remote.subscribe entry";

Duration duration_of(const ConfigNode& v, const std::string& what) {
  return v.duration(what, Duration(0), std::chrono::hours(24), "0 .. 24 h");
}

// One of two words: true for `yes`, false for `no`; `known` lists them for the message.
bool choice(const ConfigNode& v, const std::string& what, const char* yes, const char* no, const char* name,
            const std::string& context, const char* known) {
  std::string r = v.scalar(what);
  if (r == yes) return true;
  if (r == no) return false;
  throw ConfigError(v.where(), unknown_message(name, r, " in " + context, known));
}

int depth_of(const ConfigNode& v, const std::string& what) {
  const std::string t = v.scalar(what);
  Result<ParamValue> pv = parse_param_text(ParamKind::kInt, t);
  if (!pv || pv->i < 1 || pv->i > 10000) throw ConfigError(v.where(), what + " '" + t + "': expected a depth 1..10000");
  return int(pv->i);
}

// `history:` keep_last | keep_all, or (shorter) all | N, keep last N.
void history_of(const ConfigNode& v, const std::string& what, RemoteQos& c) {
  std::string h = v.scalar(what);
  if (h == "all" || h == "keep_all") {
    c.keep_all = true;
  } else if (h == "keep_last") {
    c.keep_all = false;
  } else {
    Result<ParamValue> pv = parse_param_text(ParamKind::kInt, h);
    if (!pv || pv->i < 1 || pv->i > 10000)
      throw ConfigError(v.where(), what + " '" + h + "': expected 'all' or a depth 1..10000 (keep last N), or keep_last / keep_all");
    c.keep_all = false;
    c.depth = int(pv->i);
  }
}

// `qos:` a ROS 2 profile name (default, sensor_data) or a map of policies over `base` (the
// entry's default: a publication's is ROS 2's default profile, a subscription's a best-effort
// reader that matches every common writer).
RemoteQos qos_of(const ConfigNode& q, const std::string& what, RemoteQos base) {
  if (q.is_scalar()) {
    const std::string p = q.scalar(what);
    if (p == "default") return RemoteQos();
    if (p == "sensor_data") return RemoteQos::sensor_data();
    throw ConfigError(q.where(), unknown_message("QoS profile", p, " in " + what,
                                                 "default, sensor_data, or a map {reliability, durability, history, depth, "
                                                 "deadline, liveliness}"));
  }
  RemoteQos c = base;
  q.expect_map(what);
  q.check_keys({"reliability", "history", "depth", "durability", "deadline", "liveliness"}, what);
  if (ConfigNode v = q["reliability"])
    c.reliable = choice(v, what + ".reliability", "reliable", "best_effort", "reliability", what, "reliable, best_effort");
  if (ConfigNode v = q["history"]) history_of(v, what + ".history", c);
  if (ConfigNode v = q["depth"]) c.depth = depth_of(v, what + ".depth");
  if (ConfigNode v = q["durability"])
    c.transient_local = choice(v, what + ".durability", "transient_local", "volatile", "durability", what,
                               "volatile, transient_local");
  if (ConfigNode v = q["deadline"]) c.deadline = duration_of(v, what + ".deadline");
  if (ConfigNode v = q["liveliness"]) c.lease = duration_of(v, what + ".liveliness");
  return c;
}

std::string topic_of(const ConfigNode& e, const std::string& what) {
  if (!e["topic"]) throw ConfigError(e.where(), what + " needs a 'topic', e.g. 'topic: grasp/plan'");
  std::string t = e["topic"].scalar(what + ".topic");
  if (!t.empty() && t[0] == '/') t = t.substr(1);  // a ROS name: /grasp/plan and grasp/plan are one topic
  bool ok = !t.empty() && t.back() != '/' && !(t[0] >= '0' && t[0] <= '9');
  for (size_t i = 0; ok && i < t.size(); ++i) {
    const char c = t[i];
    ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (c == '/' && i > 0 && t[i - 1] != '/');
  }
  if (!ok)
    throw ConfigError(e["topic"].where(), what + ".topic '" + t + "' is not a ROS topic name (letters, digits, '_', "
                                              "'/' between words, not starting with a digit), e.g. grasp/plan");
  return t;
}

RemoteType type_of(const ConfigNode& e, const std::string& what) {
  if (!e["type"]) return RemoteType::kFloat64MultiArray;
  std::string t = e["type"].scalar(what + ".type");
  const RemoteType* r = parse_ros_type(t);
  if (!r) throw ConfigError(e["type"].where(), unknown_message("topic type", t, " for " + what, known_ros_types()));
  return *r;
}

double rate_of(const ConfigNode& v, const std::string& what) {
  std::string t = v.scalar(what + ".rate");
  std::string num = t;
  if (num.size() > 2 && num.compare(num.size() - 2, 2, "Hz") == 0) num = num.substr(0, num.size() - 2);
  Result<ParamValue> pv = parse_param_text(ParamKind::kDouble, num);
  if (!pv || !(pv->d > 0) || pv->d > 100000)
    throw ConfigError(v.where(), what + ".rate '" + t + "': expected a rate like '10Hz' (0 < rate <= 100 kHz)");
  return pv->d;
}

RemotePublish publish_of(const ConfigNode& e, const RemoteConfig& c) {
  RemotePublish p;
  e.expect_map(kPublish);
  e.check_keys({"topic", "type", "from", "from_blackboard", "rate", "qos", "frame_id"}, kPublish);
  p.where = e.where();
  for (const auto& kv : e.entries()) p.where_of[kv.key] = kv.value.where();
  if (bool(e["from"]) == bool(e["from_blackboard"]))
    throw ConfigError(p.where, kPublish + " needs exactly one of 'from' (a vector, e.g. vision.matcher.so) and 'from_blackboard'");
  if (e["from"]) p.from = e["from"].scalar(kPublish + ".from");
  if (e["from_blackboard"]) p.from_blackboard = e["from_blackboard"].scalar(kPublish + ".from_blackboard");
  if (e["topic"]) {
    p.topic = topic_of(e, kPublish);
  } else if (!p.from.empty()) {  // the channel's topic (mca/channel.h): /vision/matcher/so -> vision/matcher/so
    Endpoint ep = parse_endpoint(p.from, p.where_of["from"]);
    p.topic = vector_topic(join(ep.path, "."), ep.kind).substr(1);
  } else {
    p.topic = "blackboards/" + p.from_blackboard;
  }
  p.type = type_of(e, kPublish);
  if (ConfigNode v = e["rate"]) p.rate_hz = rate_of(v, kPublish);
  if (ConfigNode q = e["qos"]) p.qos = qos_of(q, kPublish + " qos", RemoteQos());
  if (ConfigNode v = e["frame_id"]) {
    p.frame_id = v.scalar(kPublish + ".frame_id");
    if (p.type == RemoteType::kFloat64MultiArray)
      throw ConfigError(v.where(), kPublish + " rt/" + p.topic + ": std_msgs/msg/Float64MultiArray has no header; 'frame_id' is "
                                              "for sensor_msgs/msg/JointState, sensor_msgs/msg/Image and the mcakit_msgs records");
  }
  for (const auto& o : c.publish)
    if (o.topic == p.topic) throw ConfigError(p.where, "rt/" + p.topic + " is published twice (first at " + o.where.str() + ")");
  return p;
}

// The top-level group a subscription joins; `where` is the key that named it.
Group& group_for(Part& part, const RemoteSubscribe& s, const std::string& sub, const SourceLocation& where) {
  Module* gm = part.root().child(s.group);
  if (!gm || !gm->is_group())
    throw ConfigError(where, unknown_message("group", s.group, " for the " + sub, part.root().child_names()));
  Group& g = static_cast<Group&>(*gm);
  if (g.child(s.name))
    throw ConfigError(s.where, sub + ": group '" + s.group + "' already has a child '" + s.name +
                                   "'; give the subscription another 'name'");
  return g;
}

SourceLocation where_of(const RemoteSubscribe& s, const char* key, const SourceLocation& otherwise) {
  auto it = s.where_of.find(key);
  return it == s.where_of.end() ? otherwise : it->second;
}

void subscription_name(const ConfigNode& e, RemoteSubscribe& s) {
  s.name = s.topic.substr(s.topic.rfind('/') + 1);
  if (ConfigNode v = e["name"]) s.name = v.scalar(kSubscribe + ".name");
  check_name(s.name, "subscription", where_of(s, "name", s.where));
}

// A subscription of images into a blackboard (`to_blackboard: BOARD`, type
// sensor_msgs/msg/Image): a remote.ImageSubscription module, the board's one writer, in the
// entry's `group` (default: the part's only top-level group). Its loop takes the images into
// the board: usually the group that reads them.
void subscribe_image(Part& part, const ConfigNode& e, RemoteSubscribe& s) {
  const std::string sub = "subscription rt/" + s.topic;
  if (e["to"])
    throw ConfigError(s.where, kSubscribe + " rt/" + s.topic + " has both 'to' (a vector input) and 'to_blackboard' (an image "
                                            "board); give one of them");
  if (e["size"])
    throw ConfigError(s.where_of.at("size"), sub + ": 'size' is for a subscription without a target; an image's size is its "
                                                   "blackboard's (width, height, format)");
  s.to_blackboard = e["to_blackboard"].scalar(kSubscribe + ".to_blackboard");
  const SourceLocation bw = s.where_of.at("to_blackboard");
  if (s.type != RemoteType::kImage)
    throw ConfigError(where_of(s, "type", s.where), sub + ": a blackboard receives sensor_msgs/msg/Image, not " +
                                                        ros_type_name(s.type) + (e["type"] ? "" : " (the default)") +
                                                        "; give 'type: sensor_msgs/msg/Image'");
  BlackboardBase* b = part.blackboard(s.to_blackboard);
  if (!b) {
    std::string names;
    for (const auto& kv : part.blackboards()) names += (names.empty() ? "" : ", ") + kv.first;
    throw ConfigError(bw, unknown_message("blackboard", s.to_blackboard, " for the " + sub, names,
                                          "(none: declare it under 'blackboards:')"));
  }
  if (b->type_name() != "image")
    throw ConfigError(bw, sub + ": blackboard '" + s.to_blackboard + "' is of type '" + b->type_name() +
                              "'; images are received into image boards only");
  subscription_name(e, s);
  if (ConfigNode v = e["group"]) {
    s.group = v.scalar(kSubscribe + ".group");
  } else {
    std::vector<std::string> groups;
    for (const auto& m : part.root().children())
      if (m->is_group()) groups.push_back(m->name());
    if (groups.size() != 1)
      throw ConfigError(s.where, sub + " needs a 'group' to join: the group whose loop takes the images into blackboard '" +
                                     s.to_blackboard + "' (usually the one that reads them); groups: " +
                                     (groups.empty() ? std::string("(none)") : join(groups)));
    s.group = groups[0];
  }
  Group& g = group_for(part, s, sub, where_of(s, "group", s.where));
  auto in = std::make_unique<RemoteBoardInput>(b->type(), part.registry());
  in->board = s.to_blackboard;
  in->max_age = s.max_age;
  in->topic = s.topic;
  in->where = s.where;
  in->board_where = bw;
  in->port().set_writer_origin({sub, bw, ": receive the images into a board of their own"});
  g.add(s.name, std::move(in), "remote.ImageSubscription", s.where);
  part.bind_blackboard(s.group + "." + s.name, "image", s.to_blackboard, bw);
}

// A subscription into a vector input (`to:`) or into the module's own SO (`size:` + `group:`).
void subscribe_vector(Part& part, const ConfigNode& e, RemoteSubscribe& s) {
  if (ConfigNode v = e["to"]) s.to = v.scalar(kSubscribe + ".to");
  if (ConfigNode v = e["size"]) {
    Result<ParamValue> pv = parse_param_text(ParamKind::kInt, v.scalar(kSubscribe + ".size"));
    if (!pv || pv->i < 1 || pv->i > 1000000)
      throw ConfigError(v.where(), kSubscribe + ".size: expected a number of elements 1..1000000");
    s.size = int(pv->i);
  }
  if (s.to.empty() == (s.size == 0))
    throw ConfigError(s.where, kSubscribe + " rt/" + s.topic +
                                   " needs exactly one of 'to' (an input, e.g. hand.matcher.si) and 'size' (with 'group')");
  subscription_name(e, s);
  std::string rel;
  if (!s.to.empty()) {
    Endpoint ep = parse_endpoint(s.to, s.where_of["to"]);
    if (ep.path.size() < 2)
      throw ConfigError(s.where_of["to"], kSubscribe + ".to '" + s.to + "' must name a module inside a group, like 'hand.matcher.si'");
    s.group = ep.path[0];
    rel = s.to.substr(s.to.find('.') + 1);
  }
  if (ConfigNode v = e["group"]) s.group = v.scalar(kSubscribe + ".group");
  if (s.group.empty()) throw ConfigError(s.where, kSubscribe + " rt/" + s.topic + " needs a 'group' to join (it has no 'to')");
  Group& g = group_for(part, s, "subscription rt/" + s.topic, where_of(s, "group", where_of(s, "to", s.where)));
  auto in = std::make_unique<RemoteInput>();
  in->target = rel;
  in->fixed_size = size_t(s.size);
  in->max_age = s.max_age;
  in->topic = s.topic;
  in->where = s.where;
  g.add(s.name, std::move(in), "remote.Subscription", s.where);
}

RemoteSubscribe subscribe_of(Part& part, const ConfigNode& e) {
  RemoteSubscribe s;
  e.expect_map(kSubscribe);
  e.check_keys({"topic", "type", "to", "to_blackboard", "name", "group", "size", "max_age", "clock_tolerance", "qos"}, kSubscribe);
  s.where = e.where();
  for (const auto& kv : e.entries()) s.where_of[kv.key] = kv.value.where();
  s.topic = topic_of(e, kSubscribe);
  s.type = type_of(e, kSubscribe);
  if (ConfigNode v = e["qos"]) s.qos = qos_of(v, kSubscribe + " qos", RemoteQos::reader_default());
  s.max_age = s.qos.deadline;
  if (ConfigNode v = e["max_age"]) s.max_age = duration_of(v, kSubscribe + ".max_age");
  if (ConfigNode v = e["clock_tolerance"]) s.clock_tolerance = duration_of(v, kSubscribe + ".clock_tolerance");
  if (e["to_blackboard"]) subscribe_image(part, e, s);
  else subscribe_vector(part, e, s);
  return s;
}

// A ROS 2 node name (letters, digits, '_', not starting with a digit) or namespace ("/" or
// "/a/b": such words after each '/').
std::string ros_name_of(const ConfigNode& v, const std::string& what, bool is_namespace) {
  const std::string t = v.scalar(what);
  bool ok = !t.empty() && (!is_namespace || t[0] == '/') && (is_namespace || t.size() <= 255);
  size_t word = 0;  // letters of the current word
  for (size_t i = is_namespace ? 1 : 0; ok && i < t.size(); ++i) {
    const char c = t[i];
    if (c == '/' && is_namespace) {
      ok = word > 0;
      word = 0;
      continue;
    }
    ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    ok = ok && !(word == 0 && std::isdigit(static_cast<unsigned char>(c)));
    ++word;
  }
  ok = ok && (word > 0 || (is_namespace && t == "/"));
  if (!ok)
    throw ConfigError(v.where(), what + " '" + t + "' is not a ROS 2 " + (is_namespace ? "namespace" : "node name") +
                                     (is_namespace ? " ('/' or '/words/...' of letters, digits, '_')"
                                                   : " (letters, digits, '_', not starting with a digit)"));
  return t;
}

std::vector<ConfigNode> entries_of(const ConfigNode& r, const char* key) {
  ConfigNode l = r[key];
  if (!l) return {};
  if (!l.is_list())
    throw ConfigError(l.where(), std::string("remote.") + key + " must be a list of entries, e.g. '- {topic: grasp/plan, ...}'");
  return l.items();
}

void parse_remote(Part& part, const ConfigNode& r) {
  RemoteConfig& c = remote_config(part);
  if (c.enabled) throw ConfigError(r.where(), "'remote' is given twice (first at " + c.where.str() + "); give it once");
  c.enabled = true;
  c.where = r.where();
  r.expect_map("'remote'");
  r.check_keys({"domain", "node_name", "node_namespace", "publish_clock", "publish", "subscribe"}, "'remote'");
  if (ConfigNode v = r["publish_clock"]) c.publish_clock = v.boolean("remote.publish_clock");
  if (ConfigNode v = r["node_name"]) c.node_name = ros_name_of(v, "remote.node_name", false);
  if (ConfigNode v = r["node_namespace"]) c.node_namespace = ros_name_of(v, "remote.node_namespace", true);
  if (ConfigNode v = r["domain"]) {
    c.domain = int(v.integer("remote.domain", 0, 232));
    c.domain_from = "remote.domain at " + v.where().str();
  }
  for (const ConfigNode& e : entries_of(r, "publish")) c.publish.push_back(publish_of(e, c));
  for (const ConfigNode& e : entries_of(r, "subscribe")) c.subscribe.push_back(subscribe_of(part, e));
}

ConfigSection remote_section() {
  return {"remote", "mcakit::dds", ConfigSection::Stage::kAfterGroups, &parse_remote, [](Part& part) { check_remote(part); }};
}

}  // namespace

void resolve_domain(RemoteConfig& c) {
  if (c.domain >= 0) {
    if (c.domain_from.empty()) c.domain_from = "set by the program";
    return;
  }
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (env && *env) {
    Result<ParamValue> pv = parse_param_text(ParamKind::kInt, env);
    if (!pv || pv->i < 0 || pv->i > 232)
      throw ConfigError(c.where, std::string("ROS_DOMAIN_ID '") + env + "' is not a DDS domain id (0..232); unset it or give "
                                                                         "--domain or remote.domain");
    c.domain = int(pv->i);
    c.domain_from = "ROS_DOMAIN_ID";
    return;
  }
  c.domain = 0;
  c.domain_from = "the default (no --domain, remote.domain or ROS_DOMAIN_ID)";
}

const RemoteConfig& remote_config(const Part& part) {
  static const RemoteConfig none;
  return part.extension_or(none);
}

MCA_REGISTER_CONFIG_SECTION(remote_section())

}  // namespace mca
