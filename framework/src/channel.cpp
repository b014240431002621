// The description of a part's channels (mca/channel.h).
#include "mca/channel.h"

#include <fnmatch.h>

#include "mca/part.h"
#include "mca/registry.h"
#include "part_internal.h"

namespace mca {

std::string vector_topic(const std::string& module_path, VectorKind kind) {
  std::string t = "/";
  for (char c : module_path) t += c == '.' ? '/' : c;
  return t + "/" + to_string(kind);
}

std::vector<Channel> describe_channels(const Part& part) {
  std::vector<Channel> out;
  detail::visit(const_cast<Group&>(part.root()), [&](Module& m) {
    if (&m == &part.root()) return;
    Loop* l = part.loop_of(m);
    for (int k = 0; k < kVectorKinds; ++k) {
      const DataVector& v = m.vec(VectorKind(k));
      if (v.empty()) continue;
      Channel c;
      c.topic = vector_topic(m.path(), VectorKind(k));
      c.kind = ChannelKind::kVector;
      c.loop = l ? l->name() : "";
      c.module = &m;
      c.vector = VectorKind(k);
      for (const auto& e : v.elements()) c.elements.push_back(e.name);
      out.push_back(std::move(c));
    }
  });
  for (const auto& kv : part.blackboards()) {
    const BlackboardType* t = part.registry().find_blackboard(kv.second->type());
    if (!t || !t->codec) continue;
    std::string loop;
    if (!kv.second->writer.empty())
      if (Module* w = part.find(kv.second->writer))
        if (Loop* l = part.loop_of(*w)) loop = l->name();
    auto add = [&](const std::shared_ptr<const BoardCodec>& codec, const std::string& topic) {
      Channel c;
      c.topic = topic;
      c.kind = ChannelKind::kBlackboard;
      c.message_encoding = "json";
      c.schema_name = codec->schema_name;
      c.schema_encoding = codec->schema_encoding;
      c.schema = codec->schema;
      c.board = kv.second.get();
      c.codec = codec;
      c.loop = loop;
      out.push_back(std::move(c));
    };
    add(t->codec, "/blackboards/" + kv.first);
    for (const auto& v : t->views) add(v, "/blackboards/" + kv.first + "/" + v->topic_suffix);
  }
  for (size_t i = 0; i < out.size(); ++i) out[i].id = uint16_t(i + 1);
  return out;
}

bool topic_matches(const std::string& pattern, const std::string& topic) {
  return fnmatch(pattern.c_str(), topic.c_str(), 0) == 0;
}

std::vector<Channel> select_channels(const std::vector<Channel>& all, const std::vector<std::string>& patterns) {
  if (patterns.empty()) return all;
  std::vector<Channel> out;
  for (const auto& c : all)
    for (const auto& p : patterns)
      if (topic_matches(p, c.topic)) {
        out.push_back(c);
        break;
      }
  return out;
}

}  // namespace mca
