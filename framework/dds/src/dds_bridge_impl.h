// The state of a DdsBridge (mca/dds_bridge.h), shared by its parts: the construction of the
// DDS entities (dds_bridge.cpp), the listeners Cyclone calls on its own thread
// (dds_listeners.cpp) and the publishing thread with its cycle-synchronous hand-over
// (dds_publishing.cpp). Private to mcakit::dds.
#pragma once
#include <dds/dds.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mca/dds_bridge.h"
#include "mca/remote.h"
#include "mca/remote_config.h"
#include "mca/thread.h"
#include "record_samples.h"
#include "ros_types.h"

namespace mca {

// The ROS 2 node name of a part: remote.node_name, else the part's name with every character
// that a node name cannot have made '_' (dds_node.cpp).
std::string ros_node_name(const RemoteConfig& c, const std::string& part_name);

// /clock: a tap on the part's fastest loop that hands each cycle's time (virtual under the
// simulated clock, else the loop's monotonic schedule) to the publishing thread.
class ClockOutlet : public Tap {
 public:
  explicit ClockOutlet(WakeWord* wake) : wake_(wake) {}
  void capture(const CycleContext& ctx) override {  // real-time safe
    now_.store(ctx.now.count(), std::memory_order_release);
    wake_->wake();
  }
  // Publishing thread: the newest cycle time (ns), or -1 when none is new.
  int64_t take() {
    const int64_t t = now_.load(std::memory_order_acquire);
    if (t == taken_) return -1;
    return taken_ = t;
  }

 private:
  std::atomic<int64_t> now_{-1};
  int64_t taken_ = -1;
  WakeWord* wake_;
};

struct DdsBridge::Impl {
  struct Pub {
    RemotePublish config;
    RemoteSource source;
    RemoteOutlet* outlet = nullptr;  // owned by the part (vectors)
    RemoteBoardOutlet* board_outlet = nullptr;  // (images)
    std::string frame_id;            // the header's (images: the board's name by default)
    std::unique_ptr<dds_detail::RecordScratch> record;  // the mcakit_msgs records' sequences
    dds_entity_t topic = 0, writer = 0;
    std::string label;                 // "a,b,c": the element names, the layout's dimension label
    std::vector<char*> names;          // JointState names
    std::atomic<uint64_t> written{0};
    std::atomic<uint64_t> failed{0};
    std::atomic<int> matched{0};
    std::atomic<uint64_t> foreign_type{0};  // readers of the topic name with another type
    std::atomic<uint64_t> incompatible{0};  // offered-incompatible-QoS events
    std::atomic<bool> handed_over{false};   // see listener_arg()
    Impl* impl = nullptr;
    // publishing thread: the recent capture times (ns), their number, the cadence (the median
    // distance of consecutive ones) and the phase (the median of them carried forward by
    // whole cadences to the newest: a loop's cycles start on a grid, one late wake-up does not
    // shift the prediction)
    std::array<int64_t, 8> captures{};
    size_t captures_seen = 0;
    int64_t last_at = 0, interval = 0, phase = 0;
  };
  struct Sub {
    RemoteSubscribe config;
    RemoteInput* input = nullptr;            // a vector subscription, or
    RemoteBoardInput* board_input = nullptr;  // one into an image board
    RemoteInputStatus* status = nullptr;     // the one of them
    dds_entity_t topic = 0, reader = 0;
    std::atomic<int> matched{0};
    Impl* impl = nullptr;
    // Records: the flat vector a message is read into, and the newest accepted one.
    std::vector<double> record_in, record_newest;
    std::atomic<uint64_t> record_refused{0};
    // Images: the sample Cyclone deserialises into, preallocated for the board (its pixel
    // buffer reused for every image that fits), and the encoding the board accepts.
    sensor_msgs_msg_dds__Image_* image = nullptr;
    const char* encoding = nullptr;
    uint32_t pixel_size = 0;  // bytes of one pixel
    // Listener thread: whether a writer (by publication handle) shares this host's clock, for
    // the writers seen so far, and the writer of the newest sample used.
    struct WriterClock {
      dds_instance_handle_t writer;
      bool same;
      bool virtual_stamps;  // its header stamps are virtual time (USER_DATA clock=sim;)
    };
    std::array<WriterClock, 16> clocks{};
    size_t clocks_known = 0;
    std::atomic<uint64_t> last_writer{0};
    std::atomic<bool> handed_over{false};  // see listener_arg()
    ~Sub() {
      if (image) dds_sample_free(image, &sensor_msgs_msg_dds__Image__desc, DDS_FREE_ALL);
    }
  };

  // A listener's Pub or Sub: set up on the part's thread, then handed to Cyclone's listener
  // thread inside libddsc, whose synchronisation ThreadSanitizer cannot see (it is not built
  // with TSan). handed_over, stored with release before the listener is made and loaded with
  // acquire here, makes that hand-over visible; it changes nothing else.
  template <class T>
  static T& listener_arg(void* arg) {
    T& t = *static_cast<T*>(arg);
    (void)t.handed_over.load(std::memory_order_acquire);
    return t;
  }

  // An endpoint of a bridged topic name seen on the built-in topics (any type): whose it is.
  struct SeenEndpoint {
    std::string topic, type, qos;  // qos: its reliability, durability, deadline, liveliness
    dds_guid_t key, participant;
  };

  Part& part;
  dds_entity_t participant = 0;
  dds_guid_t own_guid{};
  dds_entity_t builtin_participants = 0;  // for the publishers' hostnames
  dds_entity_t discovery_writer = 0;      // ros_discovery_info
  std::string node_name, node_namespace;
  std::string hostname;
  std::mutex seen_mutex;  // the listener threads'
  std::atomic<bool> handed_over{false};  // the built-in topics' listeners (listener_arg())
  std::vector<SeenEndpoint> seen_writers, seen_readers;
  dds_entity_t builtin_pubs = 0, builtin_subs = 0;
  std::vector<std::unique_ptr<Pub>> pubs;
  std::vector<std::unique_ptr<Sub>> subs;
  bool virtual_time = false;  // the part runs on the simulated clock: its ROS time is virtual
  ClockOutlet* clock_outlet = nullptr;  // /clock, when remote.publish_clock (owned by the part)
  dds_entity_t clock_writer = 0;
  std::atomic<uint64_t> clock_written{0};
  WakeWord wake;
  std::atomic<uint64_t> caught{0}, woken{0};  // samples found while polling / after a sleep
  bool poll = true;                            // the cycle-synchronous hand-over (else futex only)
  std::atomic<bool> stop{false};
  std::thread thread;
  int64_t timer_late_ns = 45000;  // the publishing thread's running estimate of its timer lateness

  explicit Impl(Part& p) : part(p) {}
  ~Impl() {
    stop_thread();
    if (participant > 0) dds_delete(participant);  // deletes every child entity, waits for the listeners
  }

  void say(const std::string& line);
  void stop_thread();

  // ---- construction (dds_bridge.cpp) ----------------------------------------------------------
  void create_participant(int domain);
  dds_entity_t create_topic(const std::string& name, RemoteType t);
  void add_publication(const RemotePublish& p);
  void create_writer(Pub& pub);
  void add_subscription(const RemoteSubscribe& s);
  void prepare_image_sample(Sub& sub);
  void create_reader(Sub& sub);
  void watch_foreign_types();
  void add_clock();  // /clock (rosgraph_msgs/msg/Clock) from a tap on the fastest loop

  // ---- subscriptions (Cyclone's listener thread; dds_listeners.cpp) ---------------------------
  static void on_data(dds_entity_t reader, void* arg);
  static void on_image(dds_entity_t reader, void* arg);
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg);
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t status, void* arg);
  static void on_sub_matched(dds_entity_t, const dds_subscription_matched_status_t status, void* arg);
  static void on_pub_matched(dds_entity_t, const dds_publication_matched_status_t status, void* arg);
  static void on_builtin_pub(dds_entity_t reader, void* arg);
  static void on_builtin_sub(dds_entity_t reader, void* arg);
  void note_endpoint(const dds_builtintopic_endpoint_t& e, bool writer);

  // ---- the ROS 2 node (dds_node.cpp) -------------------------------------------------------
  void announce_node();

  // ---- source time (Cyclone's listener thread; dds_source_time.cpp) -------------------------
  // Before the first reader: its listener may run before dds_create_reader returns, and reads
  // the host name and the participants' reader made here.
  void watch_participants(bool any_subscription);
  // The age (ns, >= 0) a sample had when it arrived at `wall_now` (CLOCK_REALTIME ns), from
  // `stamp` (a header's, nullptr or zero: none) else the DDS source timestamp, when its writer
  // shares this clock; 0 (the arrival) otherwise. `reader`: the listener's (s.reader may not be
  // set yet when the first sample comes).
  int64_t age_on_arrival(Sub& s, dds_entity_t reader, const dds_sample_info_t& info,
                         const builtin_interfaces_msg_dds__Time_* stamp, int64_t wall_now);
  // Whether a writer shares this host's clock, and whether its header stamps are virtual time.
  Sub::WriterClock writer_clock(Sub& s, dds_entity_t reader, dds_instance_handle_t writer);
  // True (counted, the first said) when a sample of that age is older than max_age.
  bool stale(Sub& s, int64_t age);

  // ---- incompatible QoS (Cyclone's listener thread; dds_qos_events.cpp) ------------------------
  static void on_requested_incompatible(dds_entity_t reader, const dds_requested_incompatible_qos_status_t status, void* arg);
  static void on_offered_incompatible(dds_entity_t writer, const dds_offered_incompatible_qos_status_t status, void* arg);
  // "participant 0110abcd:..." of the endpoints of `topic` and `type` that the local `end` has
  // not matched (the ones it refused), or a note that none was seen.
  std::string unmatched_peers(dds_entity_t end, bool end_is_reader, const std::string& topic, const char* type);

  // ---- publications (the bridge's thread; dds_publishing.cpp) ---------------------------------
  bool publish_image(Pub& p);  // true when there was a new snapshot
  void publish_vector(Pub& p, const double* v, std_msgs_msg_dds__MultiArrayDimension_& dim, int64_t captured_at);
  void publish_clock();
  void note_capture(Pub& p, int64_t at);
  int64_t next_due(int64_t now) const;
  void wait_for_samples(int seen);
  void publish_loop();
};

}  // namespace mca
