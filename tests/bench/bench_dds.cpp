// One-way latency of an 8-double remote edge between two processes on this machine, against
// a bare Cyclone DDS writer and reader of the same type, QoS and size in the same run
// (interleaved sample by sample, each at 500 Hz). The sender process stamps value 0 with
// CLOCK_MONOTONIC (the framework: in the source module's sense(), the tap then hands the
// vector to the publishing thread; the floor: right before dds_write); the receiver takes the
// time in the listener as the sample arrives (the framework: the arrival stamp it writes into
// the subscription's mailbox; the floor: its own listener). Same machine, one clock.
// Then the same for a 640x480 mono8 image board published as sensor_msgs/msg/Image (received by a
// bare reader) against a bare writer of the same Image, the throughput of both 8-double
// writers and of both image writers, and the thread hand-over alone (futex wake-up against
// polling, one process).
// All of it in rounds (paired_ratio.h): each round measures subject and floor together.
//   build/tests/bench/bench_dds [--rounds R] [--samples N] [--images M]   (--help)
#include <dds/dds.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "Float64MultiArray.h"
#include "Image.h"
#include "mca/dds_bridge.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "mca/remote.h"
#include "paired_ratio.h"

using namespace mca;

namespace {

// Discovery: until the bridge's endpoints and the bare writer `w` are matched (their DDS
// statuses), at most 10 s; false (and a line on stderr) if they never are.
bool wait_for_discovery(const DdsBridge& bridge, dds_entity_t w) {
  const TimePoint end = monotonic_now() + std::chrono::seconds(10);
  for (;;) {
    dds_publication_matched_status_t st;
    dds_get_publication_matched_status(w, &st);
    if (bridge.all_matched() && st.current_count > 0) return true;
    if (monotonic_now() > end) {
      std::fprintf(stderr, "bench_dds: the endpoints did not match within 10 s (discovery on lo?)\n");
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling a status, not waiting a fixed time
  }
}


constexpr int kDomain = 65;
DdsBridge::HandOver g_hand_over;  // the last 8-double sender's
bool g_polling = true;            // the 8-double sender's bridge: polling hand-over or futex only
constexpr size_t kN = 8;

class BenchSource : public Module {
 public:
  BenchSource() {
    std::vector<ElementSpec> e;
    for (size_t i = 0; i < kN; ++i) e.push_back({"v" + std::to_string(i), "", 0, ""});
    declare(VectorKind::kSO, e);
  }
  void sense() override {
    so().set(0, double(monotonic_now().count()));
    so().set(1, double(cycle()));
  }
};

// A 640x480 gray image per cycle, its first 8 bytes the monotonic time of sense().
class BenchImage : public Module {
 public:
  BlackboardWriter<cv::Mat> image{this, "image", "the image"};
  void sense() override {
    cv::Mat& m = image.begin_write();
    m.at<unsigned char>(100, 100) = static_cast<unsigned char>(cycle());
    const int64_t t = monotonic_now().count();
    std::memcpy(m.data, &t, sizeof t);
    image.commit();
  }
};

dds_qos_t* ros_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

// Every listener of the receiving processes wakes this word after it counted a sample; the
// receivers wait on it (wait_for_samples) instead of polling their counters.
std::atomic<int> g_arrived{0};

// Until `have()` reaches `expected`, or 1 s without a sample once they began (a few may be
// lost before both ends finished matching; for throughput, where nothing is expected, the end
// of the sending), or 60 s.
template <class Have>
void wait_for_samples(Have have, size_t expected) {
  const TimePoint end = monotonic_now() + std::chrono::seconds(60);
  TimePoint last = monotonic_now();
  size_t had = 0;
  while (have() < expected && monotonic_now() < end) {
    const int seen = g_arrived.load();
    const size_t now_had = have();
    if (now_had != had) had = now_had, last = monotonic_now();
    else if (had > 0 && monotonic_now() - last > std::chrono::seconds(1)) break;
    futex_wait(&g_arrived, seen, std::chrono::milliseconds(100));
  }
}

// A listener that counts the valid samples it takes into the std::atomic<size_t> it was made with.
void on_count(dds_entity_t r, void* arg) {
  void* s[16] = {nullptr};
  dds_sample_info_t si[16];
  int k;
  while ((k = dds_take(r, s, si, 16, 16)) > 0) {
    for (int i = 0; i < k; ++i) static_cast<std::atomic<size_t>*>(arg)->fetch_add(si[i].valid_data);
    dds_return_loan(r, s, k);
  }
  futex_wake(&g_arrived);
}

struct FloorReader {
  std::vector<double> lat;
  std::atomic<size_t> n{0};
};
void on_floor(dds_entity_t r, void* arg) {
  auto& f = *static_cast<FloorReader*>(arg);
  void* s[8] = {nullptr};
  dds_sample_info_t si[8];
  int k = dds_take(r, s, si, 8, 8);
  const double now = double(monotonic_now().count());
  for (int i = 0; i < k; ++i) {
    auto* m = static_cast<std_msgs_msg_dds__Float64MultiArray_*>(s[i]);
    if (!si[i].valid_data || m->data._length != kN) continue;
    size_t at = f.n.load();
    if (at < f.lat.size()) f.lat[at] = now - m->data._buffer[0], f.n.store(at + 1);
  }
  if (k > 0) dds_return_loan(r, s, k);
  futex_wake(&g_arrived);
}

void on_image(dds_entity_t r, void* arg) {
  auto& f = *static_cast<FloorReader*>(arg);
  void* s[4] = {nullptr};
  dds_sample_info_t si[4];
  int k = dds_take(r, s, si, 4, 4);
  const double now = double(monotonic_now().count());
  for (int i = 0; i < k; ++i) {
    auto* m = static_cast<sensor_msgs_msg_dds__Image_*>(s[i]);
    if (!si[i].valid_data || m->data._length < 8) continue;
    int64_t t;
    std::memcpy(&t, m->data._buffer, sizeof t);
    size_t at = f.n.load();
    if (at < f.lat.size()) f.lat[at] = now - double(t), f.n.store(at + 1);
  }
  if (k > 0) dds_return_loan(r, s, k);
  futex_wake(&g_arrived);
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size())))];
}

// The receiving process: prints "subject p50 p90 p99 n" and "floor ..." in microseconds.
int receiver(size_t samples, int ready_fd) {
  Part part("bench_rx");
  part.add_loop("rx", LoopConfig(std::chrono::milliseconds(1)));
  Group& g = part.add_group("g", "rx");
  auto in_owner = std::make_unique<RemoteInput>();
  RemoteInput* in = in_owner.get();
  in->fixed_size = kN;
  in->topic = "bench/edge";
  g.add("edge", std::move(in_owner), "remote.Subscription");
  RemoteConfig& rc = remote_config(part);
  rc.enabled = true;
  rc.domain = kDomain;
  RemoteSubscribe s;
  s.topic = "bench/edge";
  s.name = "edge";
  s.group = "g";
  rc.subscribe.push_back(s);
  part.build();
  std::atomic<int> word{0};
  in->notify = &word;
  DdsBridge bridge(part);

  FloorReader floor;
  floor.lat.resize(samples);
  dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  dds_entity_t tp = dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/bench/floor", nullptr, nullptr);
  dds_listener_t* l = dds_create_listener(&floor);
  dds_lset_data_available(l, on_floor);
  dds_qos_t* q = ros_qos();
  dds_create_reader(pp, tp, q, l);
  dds_delete_qos(q);
  dds_delete_listener(l);
  if (write(ready_fd, "r", 1) != 1) return 1;

  std::vector<double> lat;
  lat.reserve(samples);
  // until all arrived, or 1 s without a sample once they began (a few may be lost before both
  // ends finished matching), or 60 s
  const TimePoint end = monotonic_now() + std::chrono::seconds(60);
  TimePoint last = monotonic_now();
  size_t had = 0;
  while ((lat.size() < samples || floor.n.load() < samples) && monotonic_now() < end) {
    const int seen = word.load();
    while (const double* v = in->mailbox().take())
      if (lat.size() < samples) lat.push_back(v[kN + 1] - v[0]);  // arrival less the sender's stamp
    futex_wait(&word, seen, std::chrono::milliseconds(100));
    const size_t now_had = lat.size() + floor.n.load();
    if (now_had != had) had = now_had, last = monotonic_now();
    else if (had > 0 && monotonic_now() - last > std::chrono::seconds(1)) break;
  }
  std::vector<double> fl(floor.lat.begin(), floor.lat.begin() + long(floor.n.load()));
  for (auto* v : {&lat, &fl})
    for (double& x : *v) x /= 1000.0;
  std::printf("subject %.2f %.2f %.2f %zu\n", pct(lat, 0.5), pct(lat, 0.9), pct(lat, 0.99), lat.size());
  std::printf("floor %.2f %.2f %.2f %zu\n", pct(fl, 0.5), pct(fl, 0.9), pct(fl, 0.99), fl.size());
  std::fflush(stdout);
  dds_delete(pp);
  return 0;
}

int sender(size_t samples) {
  Part part("bench_tx");
  part.add_loop("tx", LoopConfig(std::chrono::milliseconds(1)));
  Group& g = part.add_group("g", "tx");
  g.add("src", std::make_unique<BenchSource>(), "BenchSource");
  RemoteConfig& rc = remote_config(part);
  rc.enabled = true;
  rc.domain = kDomain;
  RemotePublish p;
  p.topic = "bench/edge";
  p.from = "g.src.so";
  rc.publish.push_back(p);
  part.build();
  part.use_sim_clock(true);  // the loop runs in this thread, one cycle per sample
  DdsBridge bridge(part);
  bridge.set_polling(g_polling);
  dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  dds_entity_t tp = dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/bench/floor", nullptr, nullptr);
  dds_qos_t* q = ros_qos();
  dds_entity_t w = dds_create_writer(pp, tp, q, nullptr);
  dds_delete_qos(q);
  part.start();
  bridge.start();
  if (!wait_for_discovery(bridge, w)) return 1;
  std::vector<double> d(kN, 0.0);
  std::vector<std_msgs_msg_dds__MultiArrayDimension_> dim(1);
  std::string label = "v0,v1,v2,v3,v4,v5,v6,v7";
  dim[0].label = label.data();
  dim[0].size = dim[0].stride = uint32_t(kN);
  TimePoint next = monotonic_now();
  for (size_t i = 0; i < 2 * samples; ++i) {
    next += std::chrono::microseconds(1000);
    timespec ts{time_t(next.count() / 1000000000LL), long(next.count() % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    if (i % 2 == 0) {
      part.run_cycles(1);
    } else {
      std_msgs_msg_dds__Float64MultiArray_ m{};
      m.layout.dim._length = m.layout.dim._maximum = 1;
      m.layout.dim._buffer = dim.data();
      d[1] = double(i);
      d[0] = double(monotonic_now().count());
      m.data._length = m.data._maximum = uint32_t(kN);
      m.data._buffer = d.data();
      dds_write(w, &m);
    }
  }
  g_hand_over = bridge.hand_over();
  bridge.stop();
  part.stop();
  dds_delete(pp);
  return 0;
}


// Images: the part's image board published by the framework (subject) and a bare writer of
// the same 640x480 mono8 Image (floor), both received by bare readers of this process.
int image_receiver(size_t samples, int ready_fd) {
  FloorReader subject, floor;
  subject.lat.resize(samples);
  floor.lat.resize(samples);
  dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  dds_qos_t* q = ros_qos();
  for (auto [name, sink] : {std::pair{"rt/bench/image", &subject}, std::pair{"rt/bench/image_floor", &floor}}) {
    dds_entity_t tp = dds_create_topic(pp, &sensor_msgs_msg_dds__Image__desc, name, nullptr, nullptr);
    dds_listener_t* l = dds_create_listener(sink);
    dds_lset_data_available(l, on_image);
    dds_create_reader(pp, tp, q, l);
    dds_delete_listener(l);
  }
  dds_delete_qos(q);
  if (write(ready_fd, "r", 1) != 1) return 1;
  wait_for_samples([&] { return std::min(subject.n.load(), floor.n.load()); }, samples);
  std::vector<double> a(subject.lat.begin(), subject.lat.begin() + long(subject.n.load()));
  std::vector<double> b(floor.lat.begin(), floor.lat.begin() + long(floor.n.load()));
  for (auto* v : {&a, &b})
    for (double& x : *v) x /= 1000.0;
  std::printf("subject %.2f %.2f %.2f %zu\n", pct(a, 0.5), pct(a, 0.9), pct(a, 0.99), a.size());
  std::printf("floor %.2f %.2f %.2f %zu\n", pct(b, 0.5), pct(b, 0.9), pct(b, 0.99), b.size());
  std::fflush(stdout);
  dds_delete(pp);
  return 0;
}

// The framework's side of the image lines: a 640x480 gray8 board written by BenchImage every
// cycle (simulated clock, the cycles run by the caller) and published on rt/bench/image.
std::unique_ptr<Part> image_part() {
  auto part = std::make_unique<Part>("bench_image");
  part->add_loop("tx", LoopConfig(std::chrono::milliseconds(10)));
  const BlackboardType* bt = Registry::instance().find_blackboard("image");
  if (!bt) return nullptr;
  BlackboardOptions opt;
  opt.values = {{"width", "640"}, {"height", "480"}, {"format", "gray8"}};
  part->add_blackboard(bt->make("image", opt));
  part->add_group("g", "tx").add("src", std::make_unique<BenchImage>(), "BenchImage");
  RemoteConfig& rc = remote_config(*part);
  rc.enabled = true;
  rc.domain = kDomain;
  RemotePublish p;
  p.topic = "bench/image";
  p.type = RemoteType::kImage;
  p.from_blackboard = "image";
  rc.publish.push_back(p);
  part->build();
  part->use_sim_clock(true);
  return part;
}

// The floor's side: a bare writer of the same Image on rt/bench/image_floor, and its message.
struct BareImageWriter {
  dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  dds_entity_t w = 0;
  std::vector<unsigned char> pixels = std::vector<unsigned char>(640 * 480, 0);
  BareImageWriter() {
    dds_entity_t tp = dds_create_topic(pp, &sensor_msgs_msg_dds__Image__desc, "rt/bench/image_floor", nullptr, nullptr);
    dds_qos_t* q = ros_qos();
    w = dds_create_writer(pp, tp, q, nullptr);
    dds_delete_qos(q);
  }
  ~BareImageWriter() { dds_delete(pp); }
  dds_return_t write() {
    sensor_msgs_msg_dds__Image_ m{};
    m.header.frame_id = const_cast<char*>("image");
    m.height = 480, m.width = 640, m.step = 640;
    m.encoding = const_cast<char*>("mono8");
    m.data._length = m.data._maximum = uint32_t(pixels.size());
    m.data._buffer = pixels.data();
    return dds_write(w, &m);
  }
};

int image_sender(size_t samples) {
  auto part = image_part();
  if (!part) return 1;
  DdsBridge bridge(*part);
  BareImageWriter bare;
  part->start();
  bridge.start();
  if (!wait_for_discovery(bridge, bare.w)) return 1;
  TimePoint next = monotonic_now();
  for (size_t i = 0; i < 2 * samples; ++i) {
    next += std::chrono::microseconds(5000);
    timespec ts{time_t(next.count() / 1000000000LL), long(next.count() % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    if (i % 2 == 0) {
      part->run_cycles(1);
    } else {
      const int64_t t = monotonic_now().count();
      std::memcpy(bare.pixels.data(), &t, sizeof t);
      bare.write();
    }
  }
  bridge.stop();
  part->stop();
  return 0;
}


// Throughput, 8 doubles: the sender writes as fast as it can for 0.3 s (the framework: one loop
// cycle per sample under the simulated clock, the publishing thread takes the newest of the
// latest-value mailbox; the floor: dds_write in a loop), the receiver counts what arrives.
int tp_receiver(size_t, int ready_fd) {
  Part part("bench_rx");
  part.add_loop("rx", LoopConfig(std::chrono::milliseconds(1)));
  Group& g = part.add_group("g", "rx");
  auto in_owner = std::make_unique<RemoteInput>();
  RemoteInput* in = in_owner.get();
  in->fixed_size = kN;
  in->topic = "bench/edge";
  g.add("edge", std::move(in_owner), "remote.Subscription");
  RemoteConfig& rc = remote_config(part);
  rc.enabled = true;
  rc.domain = kDomain;
  RemoteSubscribe s;
  s.topic = "bench/edge";
  s.name = "edge";
  s.group = "g";
  rc.subscribe.push_back(s);
  part.build();
  in->notify = &g_arrived;
  DdsBridge bridge(part);
  std::atomic<size_t> floor_count{0};
  dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  dds_entity_t tpc = dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/bench/floor", nullptr, nullptr);
  dds_listener_t* l = dds_create_listener(&floor_count);
  dds_lset_data_available(l, on_count);
  dds_qos_t* q = ros_qos();
  dds_create_reader(pp, tpc, q, l);
  dds_delete_qos(q);
  dds_delete_listener(l);
  if (write(ready_fd, "r", 1) != 1) return 1;
  wait_for_samples([&] { return size_t(in->received.load()) + floor_count.load(); }, SIZE_MAX);
  std::printf("subject %zu\nfloor %zu\n", size_t(in->received.load()), floor_count.load());
  std::fflush(stdout);
  dds_delete(pp);
  return 0;
}

int tp_sender(size_t) {
  Part part("bench_tx");
  part.add_loop("tx", LoopConfig(std::chrono::milliseconds(1)));
  Group& g = part.add_group("g", "tx");
  g.add("src", std::make_unique<BenchSource>(), "BenchSource");
  RemoteConfig& rc = remote_config(part);
  rc.enabled = true;
  rc.domain = kDomain;
  RemotePublish p;
  p.topic = "bench/edge";
  p.from = "g.src.so";
  rc.publish.push_back(p);
  part.build();
  part.use_sim_clock(true);
  DdsBridge bridge(part);
  dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  dds_entity_t tpc = dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, "rt/bench/floor", nullptr, nullptr);
  dds_qos_t* q = ros_qos();
  dds_entity_t w = dds_create_writer(pp, tpc, q, nullptr);
  dds_delete_qos(q);
  part.start();
  bridge.start();
  if (!wait_for_discovery(bridge, w)) return 1;
  uint64_t cycles = 0, writes = 0;
  TimePoint stop = monotonic_now() + std::chrono::milliseconds(300);
  while (monotonic_now() < stop) part.run_cycles(1), ++cycles;
  const uint64_t written = bridge.written(0);
  std::vector<double> d(kN, 0.0);
  stop = monotonic_now() + std::chrono::milliseconds(300);
  while (monotonic_now() < stop) {
    std_msgs_msg_dds__Float64MultiArray_ m{};
    d[1] = double(writes);
    m.data._length = m.data._maximum = uint32_t(kN);
    m.data._buffer = d.data();
    writes += dds_write(w, &m) == DDS_RETCODE_OK;
  }
  std::fprintf(stderr, "throughput sender: %llu loop cycles, %llu of them written by the publishing thread; floor %llu writes (0.3 s each)\n",
               (unsigned long long)cycles, (unsigned long long)written, (unsigned long long)writes);
  bridge.stop();
  part.stop();
  dds_delete(pp);
  return 0;
}

// Throughput, 640x480 mono8 images: as the 8-double one, the framework's image board (one
// loop cycle per image under the simulated clock, the publishing thread sending the newest
// snapshot) against a bare writer of the same Image in a loop, 0.3 s each; the receiver's bare
// readers count what arrives.
int img_tp_receiver(size_t, int ready_fd) {
  std::atomic<size_t> counts[2] = {{0}, {0}};
  dds_entity_t pp = dds_create_participant(kDomain, nullptr, nullptr);
  dds_qos_t* q = ros_qos();
  const char* names[2] = {"rt/bench/image", "rt/bench/image_floor"};
  for (int k = 0; k < 2; ++k) {
    dds_entity_t tp = dds_create_topic(pp, &sensor_msgs_msg_dds__Image__desc, names[k], nullptr, nullptr);
    dds_listener_t* l = dds_create_listener(&counts[k]);
    dds_lset_data_available(l, on_count);
    dds_create_reader(pp, tp, q, l);
    dds_delete_listener(l);
  }
  dds_delete_qos(q);
  if (write(ready_fd, "r", 1) != 1) return 1;
  wait_for_samples([&] { return counts[0].load() + counts[1].load(); }, SIZE_MAX);
  std::printf("subject %zu\nfloor %zu\n", counts[0].load(), counts[1].load());
  std::fflush(stdout);
  dds_delete(pp);
  return 0;
}

int img_tp_sender(size_t) {
  auto part = image_part();
  if (!part) return 1;
  DdsBridge bridge(*part);
  BareImageWriter bare;
  part->start();
  bridge.start();
  if (!wait_for_discovery(bridge, bare.w)) return 1;
  uint64_t cycles = 0, writes = 0;
  TimePoint stop = monotonic_now() + std::chrono::milliseconds(300);
  while (monotonic_now() < stop) part->run_cycles(1), ++cycles;
  const uint64_t written = bridge.written(0);
  stop = monotonic_now() + std::chrono::milliseconds(300);
  while (monotonic_now() < stop) {
    bare.pixels[0] = static_cast<unsigned char>(writes);
    writes += bare.write() == DDS_RETCODE_OK;
  }
  std::fprintf(stderr, "image throughput sender: %llu loop cycles, %llu images written by the publishing thread; floor %llu writes (0.3 s each)\n",
               (unsigned long long)cycles, (unsigned long long)written, (unsigned long long)writes);
  bridge.stop();
  part->stop();
  return 0;
}

// Forks the receiver, runs the sender, returns what the receiver printed.
std::string run_pair(int (*rx)(size_t, int), int (*tx)(size_t), size_t samples) {
  int ready[2], out[2];
  if (pipe(ready) != 0 || pipe(out) != 0) return "";
  std::fflush(stdout);  // else the child flushes our buffered lines into its pipe
  pid_t child = fork();
  if (child == 0) {
    close(ready[0]);
    dup2(out[1], 1);
    close(out[0]);
    _exit(rx(samples, ready[1]));
  }
  close(ready[1]);
  close(out[1]);
  char c;
  if (read(ready[0], &c, 1) != 1) return "";
  tx(samples);
  std::string text;
  char buf[512];
  ssize_t n;
  while ((n = read(out[0], buf, sizeof buf)) > 0) text.append(buf, size_t(n));
  int st = 0;
  waitpid(child, &st, 0);
  close(ready[0]);
  close(out[0]);
  return text;
}

struct Percentiles {
  double s50 = 0, s90 = 0, s99 = 0, f50 = 0, f90 = 0, f99 = 0;
  size_t sn = 0, fn = 0;
};
bool parse(const std::string& text, Percentiles& p) {
  if (std::sscanf(text.c_str(), "subject %lf %lf %lf %zu\nfloor %lf %lf %lf %zu", &p.s50, &p.s90, &p.s99, &p.sn, &p.f50,
                  &p.f90, &p.f99, &p.fn) == 8)
    return true;
  std::fprintf(stderr, "bench_dds: the receiver said: %s\n", text.c_str());
  return false;
}

// The hand-over alone, in one process: a thread stamps the time and makes a value visible to a
// second thread that either sleeps on a futex (woken by FUTEX_WAKE, as a publishing thread
// without polling) or polls; the second takes the time when it sees the value. p50 in us of
// `n` hand-overs, 1 ms apart.
double handover_p50(size_t n, bool poll) {
  std::atomic<int> word{0};
  std::atomic<int64_t> sent{0};
  std::atomic<bool> sleeping{false};
  std::vector<double> lat;
  lat.reserve(n);
  std::thread rx([&] {
    int seen = 0;
    while (lat.size() < n) {
      if (poll) {
        const TimePoint end = monotonic_now() + std::chrono::milliseconds(200);
        while (word.load(std::memory_order_acquire) == seen && monotonic_now() < end) {
        }
      } else {
        sleeping.store(true);
        futex_wait(&word, seen, std::chrono::milliseconds(200));
        sleeping.store(false);
      }
      const int now_word = word.load(std::memory_order_acquire);
      if (now_word == seen) break;  // the sender stopped
      lat.push_back(double(monotonic_now().count() - sent.load()) / 1000.0);
      seen = now_word;
    }
  });
  TimePoint next = monotonic_now();
  for (size_t i = 0; i < n; ++i) {
    next += std::chrono::milliseconds(1);
    timespec ts{time_t(next.count() / 1000000000LL), long(next.count() % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    sent.store(monotonic_now().count());
    if (poll) word.fetch_add(1, std::memory_order_release);
    else futex_wake(&word);
  }
  rx.join();
  return pct(lat, 0.5);
}

void usage() {
  std::printf(
      "bench_dds [--rounds R] [--samples N] [--images M]\n"
      "  R rounds (default 7; fewer than 7 make every targeted line MISSED), each with, close together:\n"
      "  - one-way latency of an 8-double remote edge between two processes against a bare Cyclone\n"
      "    writer and reader of the same type and QoS, sample by sample interleaved (N of each, default 500);\n"
      "    then the same with the publishing thread's polling off (futex wake-up only);\n"
      "  - the same for a 640x480 mono8 image board as sensor_msgs/msg/Image (M of each, default 50);\n"
      "  - throughput of the 8-double edge and of the bare writer, and of the image board and a bare\n"
      "    Image writer, 0.3 s each;\n"
      "  - the thread hand-over alone in one process: futex wake-up of a sleeping thread, and polling.\n"
      "  Lines: the median of the per-round pairs (paired_ratio.h); target: 8-double p50 <= floor + 5 us.\n"
      "  Loopback only (config/dds/loopback.xml unless CYCLONEDDS_URI is set), DDS domain %d. Exit 1 when\n"
      "  a targeted line is missed or a round failed.\n",
      kDomain);
}
}  // namespace

MCA_REGISTER_MODULE(BenchSource, "bench.Source", "8 values, value 0 the monotonic time of sense()")

int main(int argc, char** argv) {
  size_t samples = 500, images = 50, rounds = 7;
  for (int i = 1; i < argc; ++i) {
    const bool more = i + 1 < argc;
    if (std::strcmp(argv[i], "--samples") == 0 && more) samples = size_t(std::atol(argv[++i]));
    else if (std::strcmp(argv[i], "--images") == 0 && more) images = size_t(std::atol(argv[++i]));
    else if (std::strcmp(argv[i], "--rounds") == 0 && more) rounds = size_t(std::atol(argv[++i]));
    else {
      usage();
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  if (samples == 0 || images == 0 || rounds == 0 || rounds > 100) {
    usage();
    return 2;
  }
  // This thread runs the sender's loop cycles (simulated clock) and the bare writer: its sleeps
  // get the 1 ns timer slack that a real loop thread sets (framework/src/loop.cpp).
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  if (!std::getenv("CYCLONEDDS_URI")) {
    std::string uri = "file://" + std::string(MCA_SOURCE_DIR) + "/config/dds/loopback.xml";
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  }
  using bench::PairedLine;
  PairedLine p50("8 doubles one-way p50 (us) vs bare Cyclone", "us", 5.0, PairedLine::Compare::kDifference);
  PairedLine p99("8 doubles one-way p99 (us) vs bare Cyclone", "us", std::nullopt, PairedLine::Compare::kDifference);
  PairedLine p50_futex("  the same p50, futex hand-over only (no poll)", "us", std::nullopt, PairedLine::Compare::kDifference);
  PairedLine img("640x480 mono8 Image one-way p50 vs bare", "us", std::nullopt);
  PairedLine thr("8 doubles throughput (samples/s) vs bare", "1/s", std::nullopt);
  PairedLine img_thr("640x480 mono8 Image throughput (1/s) vs bare", "1/s", std::nullopt);
  PairedLine hand("hand-over in one process p50: futex vs polling", "us", std::nullopt, PairedLine::Compare::kDifference);
  bool failed = false;
  uint64_t polled = 0, woken = 0;
  for (size_t r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "round %zu/%zu\n", r + 1, rounds);
    Percentiles e, im, ef;
    g_polling = true;
    if (parse(run_pair(receiver, sender, samples), e)) {
      p50.add(e.s50, e.f50);
      p99.add(e.s99, e.f99);
      std::fprintf(stderr, "  8 doubles: p50 %.2f / %.2f us, p90 %.2f / %.2f, p99 %.2f / %.2f, samples %zu / %zu\n", e.s50,
                   e.f50, e.s90, e.f90, e.s99, e.f99, e.sn, e.fn);
      polled += g_hand_over.polled, woken += g_hand_over.woken;
    } else {
      failed = true;
    }
    g_polling = false;  // the same, the publishing thread woken by the futex only
    if (parse(run_pair(receiver, sender, samples), ef)) {
      p50_futex.add(ef.s50, ef.f50);
      std::fprintf(stderr, "  8 doubles, futex hand-over only: p50 %.2f / %.2f us, p99 %.2f / %.2f\n", ef.s50, ef.f50, ef.s99, ef.f99);
    } else {
      failed = true;
    }
    if (parse(run_pair(image_receiver, image_sender, images), im)) {
      img.add(im.s50, im.f50);
      std::fprintf(stderr, "  image: p50 %.2f / %.2f us, p99 %.2f / %.2f, samples %zu / %zu\n", im.s50, im.f50, im.s99, im.f99,
                   im.sn, im.fn);
    } else {
      failed = true;
    }
    const std::string t = run_pair(tp_receiver, tp_sender, 0);
    size_t sub = 0, flo = 0;
    if (std::sscanf(t.c_str(), "subject %zu\nfloor %zu", &sub, &flo) == 2) thr.add(double(sub) / 0.3, double(flo) / 0.3);
    else failed = true;
    const std::string ti = run_pair(img_tp_receiver, img_tp_sender, 0);
    if (std::sscanf(ti.c_str(), "subject %zu\nfloor %zu", &sub, &flo) == 2) img_thr.add(double(sub) / 0.3, double(flo) / 0.3);
    else failed = true;
    hand.add(handover_p50(300, false), handover_p50(300, true));
  }
  std::printf("bench_dds: %zu rounds; the publishing thread met %llu samples while polling and %llu after a sleep\n", rounds,
              (unsigned long long)polled, (unsigned long long)woken);
  const int missed = bench::print_paired({p50, p50_futex, p99, img, thr, img_thr, hand}, "diff|ratio");
  if (failed) std::printf("a round failed (see stderr)\n");
  return missed == 0 && !failed ? 0 : 1;
}
