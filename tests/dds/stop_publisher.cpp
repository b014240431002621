// A publisher process for the SIGSTOP test (test_dds_staleness.cpp), over bare libddsc with the
// wire tests' own types: once matched it writes Float64MultiArray samples of 8 values, each
// value the wall-clock time (ns) of the sample's capture, which is also its DDS source
// timestamp, every 2 ms. After capturing sample `stop_at` it stops itself (SIGSTOP) before
// writing it, as a process stopped between capture and write would, and writes it when
// continued. Usage: dds_stop_publisher DOMAIN TOPIC STOP_AT (runs until killed, at most 60 s).
#include <dds/dds.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "Float64MultiArray.h"

namespace {

int64_t wall_ns() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: dds_stop_publisher DOMAIN TOPIC STOP_AT\n");
    return 2;
  }
  const dds_entity_t pp = dds_create_participant(dds_domainid_t(std::atoi(argv[1])), nullptr, nullptr);
  const dds_entity_t tp = dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, argv[2], nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t w = dds_create_writer(pp, tp, q, nullptr);
  dds_delete_qos(q);
  if (w < 0) return 1;
  const long stop_at = std::atol(argv[3]);
  const timespec pace{0, 2000000};
  // until matched: woken by the writer's publication-matched status, not polled
  dds_set_status_mask(w, DDS_PUBLICATION_MATCHED_STATUS);
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, w, 0);
  for (;;) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count > 0) break;
    dds_waitset_wait(ws, nullptr, 0, DDS_SECS(1));
  }
  std::fprintf(stderr, "matched\n");
  for (long i = 0; i < 30000; ++i) {
    const int64_t captured = wall_ns();
    double values[8];
    for (double& v : values) v = double(captured);
    if (i == stop_at) std::raise(SIGSTOP);
    std_msgs_msg_dds__Float64MultiArray_ m{};
    m.data._buffer = values;
    m.data._length = m.data._maximum = 8;
    dds_write_ts(w, &m, captured);
    nanosleep(&pace, nullptr);  // the publishing rate (500 Hz), not a wait for anything
  }
  dds_delete(pp);
  return 0;
}
