// say_line (mca/say.h): lines said by several threads at once reach stderr whole, each once,
// even when they are longer than a pipe keeps whole (PIPE_BUF). Before it, the part's main
// thread and a DDS listener thread wrote "[hand] mca: remote: mca: running" between them, and a
// launcher waiting for "mca: remote: rt/grasp/plan: 1 publisher(s) matched" never saw it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <climits>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "mca/say.h"

namespace {

// Everything written on fd 2 while `fn` runs (stderr is a pipe meanwhile, read by a thread).
template <class Fn>
std::string captured_stderr(Fn fn) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const int saved = ::dup(2);
  ::dup2(fds[1], 2);
  ::close(fds[1]);
  std::string out;
  std::thread reader([&] {
    char buf[65536];
    for (;;) {
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, size_t(n));
    }
  });
  fn();
  ::dup2(saved, 2);  // the last write end closes: the reader sees the end
  ::close(saved);
  reader.join();
  ::close(fds[0]);
  return out;
}

// Line n of thread t: its own text, padded to a length that varies from 10 bytes to twice PIPE_BUF.
std::string line_of(int t, int n) {
  std::string head = "thread " + std::to_string(t) + " line " + std::to_string(n) + ":";
  const size_t length = 10 + size_t((n * 997 + t * 131) % (2 * PIPE_BUF));
  if (head.size() < length) head.append(length - head.size(), char('a' + t));
  return head;
}

TEST(SayLine, LinesOfManyThreadsAtOnceArriveWholeAndOnce) {
  constexpr int kThreads = 4, kLines = 400;
  const std::string out = captured_stderr([&] {
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([t] {
        for (int n = 0; n < kLines; ++n) mca::say_line(line_of(t, n));
      });
    for (auto& th : threads) th.join();
  });
  std::map<std::string, int> seen;
  std::istringstream in(out);
  std::string line;
  size_t count = 0;
  while (std::getline(in, line)) {
    ++seen[line];
    ++count;
  }
  EXPECT_EQ(count, size_t(kThreads * kLines));
  int missing = 0;
  for (int t = 0; t < kThreads; ++t)
    for (int n = 0; n < kLines; ++n) {
      const auto it = seen.find(line_of(t, n));
      if (it == seen.end() || it->second != 1) ++missing;
    }
  EXPECT_EQ(missing, 0) << "lines cut, merged or repeated among " << count << " read";
  EXPECT_EQ(out.back(), '\n');
}

TEST(SayLine, ALineThatEndsInANewlineGetsNoSecond) {
  const std::string out = captured_stderr([] {
    mca::say_line("mca: running\n");
    mca::say_line("mca: stopping");
    mca::say_line("");
  });
  EXPECT_EQ(out, "mca: running\nmca: stopping\n\n");
}

}  // namespace
