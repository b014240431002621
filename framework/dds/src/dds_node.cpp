// The part as a ROS 2 node (dds_bridge_impl.h): rmw_cyclonedds tells the ROS graph which DDS
// endpoints belong to which node by publishing, per participant, an
// rmw_dds_common/msg/ParticipantEntitiesInfo on the topic ros_discovery_info (reliable,
// transient local, keep last 1, so that a late `ros2 node list` sees it): the participant's
// gid (its GUID) and, per node, its namespace, name and the gids of its readers and writers.
// The bridge announces one node, once its endpoints exist.
#include <cctype>
#include <cstring>
#include <stdexcept>

#include "dds_bridge_impl.h"
#include "dds_qos.h"
#include "mca/part.h"

namespace mca {

using dds_detail::dds_error;

namespace {

void gid_of(dds_entity_t e, rmw_dds_common_msg_dds__Gid_& g) {
  dds_guid_t guid{};
  dds_get_guid(e, &guid);
  static_assert(sizeof g.data == sizeof guid.v, "a gid is a GUID");
  std::memcpy(g.data, guid.v, sizeof g.data);
}

}  // namespace

std::string ros_node_name(const RemoteConfig& c, const std::string& part_name) {
  if (!c.node_name.empty()) return c.node_name;
  std::string n;
  for (char ch : part_name) n += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  if (n.empty() || std::isdigit(static_cast<unsigned char>(n[0]))) n = "mca_" + n;
  return n;
}

void DdsBridge::Impl::announce_node() {
  const RemoteConfig& rc = remote_config(static_cast<const Part&>(part));
  node_name = ros_node_name(rc, part.name());
  node_namespace = rc.node_namespace;
  const dds_entity_t tp = dds_create_topic(participant, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                                           "ros_discovery_info", nullptr, nullptr);
  if (tp < 0) throw std::runtime_error(dds_error("remote: cannot create topic ros_discovery_info", tp));
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  discovery_writer = dds_create_writer(participant, tp, q, nullptr);
  dds_delete_qos(q);
  if (discovery_writer < 0) throw std::runtime_error(dds_error("remote: cannot create the ros_discovery_info writer", discovery_writer));
  std::vector<rmw_dds_common_msg_dds__Gid_> readers(subs.size()), writers(pubs.size());
  for (size_t i = 0; i < subs.size(); ++i) gid_of(subs[i]->reader, readers[i]);
  for (size_t i = 0; i < pubs.size(); ++i) gid_of(pubs[i]->writer, writers[i]);
  if (clock_writer > 0) writers.emplace_back(), gid_of(clock_writer, writers.back());
  rmw_dds_common_msg_dds__NodeEntitiesInfo_ node{};
  std::strncpy(node.node_namespace, node_namespace.c_str(), sizeof node.node_namespace - 1);  // string<256>
  std::strncpy(node.node_name, node_name.c_str(), sizeof node.node_name - 1);
  node.reader_gid_seq._buffer = readers.data();
  node.reader_gid_seq._length = node.reader_gid_seq._maximum = uint32_t(readers.size());
  node.writer_gid_seq._buffer = writers.data();
  node.writer_gid_seq._length = node.writer_gid_seq._maximum = uint32_t(writers.size());
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ info{};
  gid_of(participant, info.gid);
  info.node_entities_info_seq._buffer = &node;
  info.node_entities_info_seq._length = info.node_entities_info_seq._maximum = 1;
  const dds_return_t rc2 = dds_write(discovery_writer, &info);
  if (rc2 != DDS_RETCODE_OK) say(dds_error("ros_discovery_info: write failed", rc2));
  say("ROS 2 node " + std::string(node_namespace == "/" ? "/" : node_namespace + "/") + node_name + " (" +
      std::to_string(subs.size()) + " subscription(s), " + std::to_string(pubs.size()) + " publication(s)) on ros_discovery_info");
}

}  // namespace mca
