// Every thread of a running grasp part says what it is: the part runs on the real clock with
// the live server and a recording, and /proc/<pid>/task/*/comm is read over its whole run
// (threads made late, e.g. a library's pool on its first use, are seen too). A name is one of
// the part's own ("mca:..."), the main thread's (the program's name, for that thread only),
// and none appears twice: a pool of workers would inherit its creator's name.
#include <dirent.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

// The names the grasp part's threads must have: its loops (config/grasp_part.yaml and
// stereo_grasp.yaml: vision, hand), the recorder, the live server, the overlay writer, the
// trace drainer of part_main (there on the real clock with or without --trace). The
// part has no remote: block, so no DDS (Cyclone DDS) thread may appear.
const std::set<std::string> kOurs = {"mca:loop:vision", "mca:loop:hand", "mca:rec", "mca:live", "mca:overlay",
                                      "mca:trace"};

// tid -> name of every thread of `pid` now (threads that end while being read are skipped).
std::map<int, std::string> thread_names(pid_t pid) {
  std::map<int, std::string> names;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (!d) return names;
  while (dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream in(dir + "/" + e->d_name + "/comm");
    std::string name;
    if (std::getline(in, name)) names[std::stoi(e->d_name)] = name;
  }
  closedir(d);
  return names;
}

struct PartRun {
  std::string err;
  bool ran = false;        // "mca: running" was seen
  bool timed_out = false;  // the part had to be killed
  int status = 0;
  std::map<int, std::string> seen;  // every thread seen while it ran
};

// Runs the grasp part for `seconds` of real time (it ends by itself); reads its threads from
// its readiness line until it exits. Everything is bounded: after `limit` it is killed.
PartRun run_grasp_part(const std::string& dir, int seconds, std::chrono::seconds limit) {
  int err[2];
  EXPECT_EQ(pipe(err), 0);
  const std::string record = dir + "/run.mcap";
  pid_t pid = fork();
  if (pid == 0) {
    dup2(err[1], 2);
    close(err[0]);
    if (chdir(dir.c_str()) != 0) _exit(126);  // the part's out/ folders go there
    if (!freopen("/dev/null", "w", stdout)) _exit(126);
    const std::string duration = std::to_string(seconds) + "s";
    execl(MCA_GRASP_PART, MCA_GRASP_PART, MCA_SOURCE_DIR "/config/grasp_part.yaml", "--live", "0", "--record",
          record.c_str(), "--duration", duration.c_str(), "--quiet", (char*)nullptr);
    _exit(127);
  }
  close(err[1]);
  PartRun r;
  const Clock::time_point deadline = Clock::now() + limit;
  pollfd fd{err[0], POLLIN, 0};
  bool open = true;
  while (open) {
    if (Clock::now() > deadline) {
      kill(pid, SIGKILL);
      r.timed_out = true;
      break;
    }
    // while it runs, look at its threads between reads of its stderr (every 10 ms at most)
    if (poll(&fd, 1, r.ran ? 10 : 1000) > 0) {
      char buf[4096];
      ssize_t n = read(err[0], buf, sizeof buf);
      if (n <= 0) open = false;
      else r.err.append(buf, size_t(n));
    }
    if (!r.ran && r.err.find("mca: running\n") != std::string::npos) r.ran = true;
    if (r.ran && open)
      for (const auto& [tid, name] : thread_names(pid)) r.seen[tid] = name;  // the newest: a thread names itself as it starts
  }
  close(err[0]);
  waitpid(pid, &r.status, 0);
  return r;
}

TEST(ThreadNames, EveryThreadOfARunningGraspPartSaysWhatItIs) {
  char tmpl[] = "/tmp/mca_thread_names_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  PartRun r = run_grasp_part(dir, 3, std::chrono::seconds(120));
  ASSERT_FALSE(r.timed_out) << "the part did not end within 120 s\n" << r.err;
  ASSERT_TRUE(r.ran) << "no 'mca: running' line\n" << r.err;
  ASSERT_TRUE(WIFEXITED(r.status)) << r.err;
  EXPECT_EQ(WEXITSTATUS(r.status), 0) << r.err;

  std::map<std::string, int> count;  // name -> threads of that name
  std::string unknown;
  for (const auto& [tid, name] : r.seen) {
    ++count[name];
    const bool main_thread = name == "grasp_part";  // the kernel's name: the program's, cut to 15
    if (!kOurs.count(name) && !main_thread) unknown += " " + name + " (tid " + std::to_string(tid) + ")";
  }
  EXPECT_EQ(unknown, "") << "threads whose name is not one of the part's";
#if defined(__SANITIZE_THREAD__)
  // ThreadSanitizer's runtime starts a background thread of its own before main; it carries
  // the program's name like the main thread.
  constexpr int kProgramNamed = 2;
#else
  constexpr int kProgramNamed = 1;
#endif
  EXPECT_EQ(count["grasp_part"], kProgramNamed) << "only the main thread may carry the program's name: another thread "
                                                   "was not named (it inherited its creator's)";
  for (const std::string& n : kOurs) EXPECT_EQ(count[n], 1) << "threads named " << n;
  std::remove((dir + "/run.mcap").c_str());
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
