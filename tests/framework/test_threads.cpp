// Named threads (mca/thread.h): a thread carries its name before its work runs, a name the
// kernel would cut is refused, loop threads are named after their loop (what is not permitted,
// SCHED_FIFO without the rights: test_realtime.cpp, PartExecutable); and fault reports
// are counted per part: a fault in one part is not a report of another in the same process.
#include <dirent.h>
#include <sched.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <set>
#include <stdexcept>
#include <string>

#include "mca/part.h"
#include "mca/thread.h"
#include "mocks.h"

using namespace mca;
using namespace mca::test;
using std::chrono::milliseconds;

namespace {
std::multiset<std::string> names_of_this_process() {
  std::multiset<std::string> names;
  DIR* d = opendir("/proc/self/task");
  if (!d) return names;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream in(std::string("/proc/self/task/") + e->d_name + "/comm");
    std::string n;
    if (std::getline(in, n)) names.insert(n);
  }
  closedir(d);
  return names;
}

class Throws : public Module {
 public:
  void sense() override { throw std::runtime_error("the sensor cable is cut"); }
};
}  // namespace

TEST(NamedThread, CarriesItsNameBeforeItsWorkRuns) {
  std::string seen;
  std::thread t = start_named_thread("mca:test", [&] { seen = current_thread_name(); });
  t.join();
  EXPECT_EQ(seen, "mca:test");
}

TEST(NamedThread, ANameTheKernelWouldCutIsRefused) {
  EXPECT_THROW(start_named_thread("mca:sixteen-chars", [] {}), std::invalid_argument);
  EXPECT_THROW(start_named_thread("", [] {}), std::invalid_argument);
  std::thread t = start_named_thread("fifteen-chars..", [] {});  // exactly 15: kept whole
  t.join();
  EXPECT_EQ(thread_name("mca:loop:", "vision_and_more"), "mca:loop:vision");
  EXPECT_EQ(thread_name("mca:loop:", "hand"), "mca:loop:hand");
}

// What the system refuses comes back as a Status naming it, and the thread runs anyway.
TEST(NamedThread, WhatIsNotPermittedIsReturnedAndTheThreadRunsAnyway) {
  ThreadOptions o;
  o.name = "mca:test-cpu";
  o.cpu = CPU_SETSIZE - 1;  // no machine this runs on has 1024 CPUs
  o.what = "the test thread";
  std::string seen;
  StartedThread refused = start_named_thread(o, [&] { seen = current_thread_name(); });
  refused.thread.join();
  EXPECT_EQ(seen, "mca:test-cpu");
  ASSERT_FALSE(refused.status.ok());
  EXPECT_EQ(refused.status.message().find("cannot pin the test thread to CPU " + std::to_string(CPU_SETSIZE - 1) + ": "),
            0u)
      << refused.status.message();

  ThreadOptions plain;
  plain.name = "mca:test-ok";
  StartedThread ok = start_named_thread(plain, [] {});
  ok.thread.join();
  EXPECT_TRUE(ok.status.ok()) << ok.status.message();
}

TEST(NamedThread, LoopThreadsAreNamedAfterTheirLoop) {
  Part part("t");
  part.add_loop("hand", LoopConfig{milliseconds(5)});
  part.add_loop("vision_and_more", LoopConfig{milliseconds(5)});
  part.add_group("a", "hand").add<Counter>("c");
  part.add_group("b", "vision_and_more").add<Counter>("c");
  part.start();  // returns once every loop thread runs, named
  const std::multiset<std::string> names = names_of_this_process();
  part.stop();
  EXPECT_EQ(names.count("mca:loop:hand"), 1u);
  EXPECT_EQ(names.count("mca:loop:vision"), 1u) << "cut to the kernel's 15 characters";
}

TEST(FaultReports, AFaultInOnePartIsNotAFaultReportOfAnother) {
  Part a("a"), b("b");
  for (Part* p : {&a, &b}) {
    p->add_loop("main", LoopConfig{milliseconds(10)});
    p->use_sim_clock(true);
  }
  a.add_group("g", "main").add<Throws>("bad");
  b.add_group("g", "main").add<Counter>("good");
  a.start();
  b.start();
  testing::internal::CaptureStderr();
  a.run_for(milliseconds(50));  // 5 faults: reports of the 1st, 2nd and 4th
  const std::string a_err = testing::internal::GetCapturedStderr();
  testing::internal::CaptureStderr();
  b.run_for(milliseconds(50));
  const std::string b_err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(a.loop("main")->fault_reports(), 3u);
  EXPECT_EQ(b.loop("main")->fault_reports(), 0u) << "part b counts part a's faults";
  EXPECT_NE(a_err.find("mca: module fault #4 in g.bad.sense()"), std::string::npos) << a_err;
  EXPECT_EQ(b_err, "");
  a.stop();
  b.stop();
}
