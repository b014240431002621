// From the command line: `mca run --live`, a part executable's --live, the `live:` config
// block, `mca live list|echo|get|set` and its errors, and Foxglove's own client library
// (tests/node/check_live.mjs, @foxglove/ws-protocol) against a running grasp part.
// Children run in their own process group; each test waits for the part's readiness line
// ("mca: live: ws://...") and stops it with SIGTERM.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>

#include "tools/cli_support.h"

using mca::test::Result;
using mca::test::run;
using mca::test::scaled;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kMca = MCA_TOOL;
const std::string kNodeDir = std::string(MCA_SOURCE_DIR) + "/tests/node";

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "mca_livecli_" + std::to_string(getpid()) + "_" + name;
}

// A config with writes on: the grasp part, live on any free port.
std::string writable_config() {
  std::string f = temp_path("grasp_live.yaml");
  std::ofstream(f) << "part: grasp\ninclude: " << MCA_SOURCE_DIR << "/config/grasp_part.yaml\n"
                   << "live: {port: 0, allow_writes: true}\n";
  return f;
}

// A part started in its own process group, its stderr read until the live URL.
struct Child {
  pid_t pid = -1;
  int err = -1;
  std::string err_text, out_file, url;

  explicit Child(const std::string& cmd) {
    out_file = temp_path("child_" + std::to_string(reinterpret_cast<uintptr_t>(this)) + ".out");
    int p[2];
    if (pipe(p) != 0) return;
    pid = fork();
    if (pid == 0) {
      setpgid(0, 0);
      dup2(p[1], 2);
      int o = open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(o, 1);
      close(p[0]);
      close(p[1]);
      if (chdir(MCA_SOURCE_DIR) != 0) _exit(127);
      execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), nullptr);
      _exit(127);
    }
    setpgid(pid, pid);
    close(p[1]);
    err = p[0];
    fcntl(err, F_SETFL, O_NONBLOCK);
  }
  // Reads stderr until `pattern` appears (true) or the child ends / `timeout` passes.
  bool wait_for(const std::string& pattern, std::chrono::seconds timeout = scaled(std::chrono::seconds(60))) {
    const auto end = Clock::now() + timeout;
    char buf[4096];
    while (err_text.find(pattern) == std::string::npos && Clock::now() < end) {
      pollfd pf{err, POLLIN, 0};
      if (poll(&pf, 1, 100) <= 0) continue;
      ssize_t n = read(err, buf, sizeof buf);
      if (n <= 0) break;
      err_text.append(buf, size_t(n));
    }
    return err_text.find(pattern) != std::string::npos;
  }
  bool wait_ready() {
    if (!wait_for("mca: running")) return false;
    std::smatch m;
    if (!std::regex_search(err_text, m, std::regex("mca: live: (ws://[0-9.]+:[0-9]+)"))) return false;
    url = m[1];
    return true;
  }
  // SIGTERM to the group, then its exit code (SIGKILL after 20 s).
  int stop() {
    if (pid <= 0) return -1;
    kill(-pid, SIGTERM);
    int status = 0;
    const auto end = Clock::now() + scaled(std::chrono::seconds(20));
    while (waitpid(pid, &status, WNOHANG) == 0) {
      if (Clock::now() > end) {
        kill(-pid, SIGKILL);
        waitpid(pid, &status, 0);
        break;
      }
      char buf[4096];  // keep draining stderr
      for (ssize_t n; (n = read(err, buf, sizeof buf)) > 0;) err_text.append(buf, size_t(n));
      usleep(10000);
    }
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string out() const {
    std::ifstream f(out_file);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  ~Child() {
    if (pid > 0) {
      kill(-pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
    if (err >= 0) close(err);
    std::remove(out_file.c_str());
  }
};

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

int free_port() {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  close(fd);
  return ntohs(a.sin_port);
}

const char* kQuietOutputs = " --set hand.heatmap.every_n=0 --set vision.overlay.every_n=0";

}  // namespace

TEST(LiveCli, ListEchoGetSetAgainstARunningGraspPart) {
  const std::string cfg = writable_config();
  Child part(kMca + " run " + cfg + " --duration " + std::to_string(scaled(120L)) + "s" + kQuietOutputs);
  ASSERT_TRUE(part.wait_ready()) << part.err_text;
  const std::string u = " " + part.url + " ";

  Result r = run(kMca + " live list" + u);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "server:       grasp (foxglove.sdk.v1)")) << r.out;
  EXPECT_TRUE(has(r.out, "clientPublish")) << r.out;
  EXPECT_TRUE(has(r.out, "/hand/controller/so")) << r.out;
  EXPECT_TRUE(has(r.out, "/blackboards/left_image")) << r.out;
  EXPECT_TRUE(has(r.out, "foxglove.CompressedImage")) << r.out;

  r = run(kMca + " live echo" + u + "/hand/controller/so --count 3");
  EXPECT_EQ(r.code, 0) << r.out;
  std::regex line("^[0-9]+\\.[0-9]{9} \\{\"state\":[-0-9.e]+,\"grasp_error\":.*\\}$");
  int lines = 0;
  std::istringstream in(r.out);
  for (std::string l; std::getline(in, l);) {
    EXPECT_TRUE(std::regex_match(l, line)) << l;
    ++lines;
  }
  EXPECT_EQ(lines, 3) << r.out;

  if (access("/usr/bin/script", X_OK) == 0) {  // on a terminal: a table redrawn in place
    r = run("script -qec '" + kMca + " live echo" + u + "/hand/controller/so --count 2' /dev/null");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_TRUE(has(r.out, "\033[H\033[2J/hand/controller/so   t = ")) << r.out;
    EXPECT_TRUE(std::regex_search(r.out, std::regex("\n  grasp_error +[-0-9.e]+\r?\n"))) << r.out;
    EXPECT_FALSE(has(r.out, "{\"state\"")) << r.out;  // no JSON lines
  }

  r = run(kMca + " live echo" + u + "/blackboards/left_image --count 1");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "\"format\":\"png\"")) << r.out.substr(0, 400);
  EXPECT_TRUE(has(r.out, "characters)")) << r.out.substr(0, 400);  // the base64 is summarised

  r = run(kMca + " live get" + u + "'hand.gripper.*'");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "hand.gripper.error_u_mm = 6\n")) << r.out;
  EXPECT_FALSE(has(r.out, "vision.")) << r.out;

  r = run(kMca + " live set" + u + "hand.gripper.error_u_mm 4.5");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "hand.gripper.error_u_mm = 4.5\n");
  r = run(kMca + " live get" + u + "hand.gripper.error_u_mm");
  EXPECT_EQ(r.out, "hand.gripper.error_u_mm = 4.5\n");
  r = run(kMca + " live set" + u + "hand.gripper.error_v_mm -1");  // a negative value is not an option
  EXPECT_EQ(r.code, 0) << r.out;

  // errors: a static parameter, an unknown one, a wrong type, an unknown topic
  r = run(kMca + " live set" + u + "hand.gripper.max_opening_mm 80");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "is static")) << r.out;
  r = run(kMca + " live set" + u + "hand.gripper.nope 1");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "unknown parameter 'hand.gripper.nope'")) << r.out;
  r = run(kMca + " live set" + u + "hand.gripper.error_u_mm fast");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "give a number, not a string")) << r.out;
  r = run(kMca + " live echo" + u + "/hand/nope/so --count 1");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "no channel '/hand/nope/so'")) << r.out;
  EXPECT_TRUE(has(r.out, "/hand/controller/so")) << r.out;  // the near ones
  r = run(kMca + " live get" + u + "'nothing.*'");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "no parameter matches 'nothing.*'")) << r.out;

  EXPECT_EQ(part.stop(), 0) << part.err_text;
  const std::string out = part.out();
  EXPECT_TRUE(std::regex_search(out, std::regex("live: ws://127\\.0\\.0\\.1:[0-9]+: [0-9]+ clients served, [0-9]+ messages sent, 0 dropped \\(send queues\\)")))
      << out;
  std::remove(cfg.c_str());
}

TEST(LiveCli, PartExecutableServesWithLivePortAndIsReadOnlyByDefault) {
  const int port = free_port();
  Child part(std::string(MCA_GRASP_PART) + " --live " + std::to_string(port) + " --duration " + std::to_string(scaled(120L)) + "s" + kQuietOutputs);
  ASSERT_TRUE(part.wait_ready()) << part.err_text;
  EXPECT_EQ(part.url, "ws://127.0.0.1:" + std::to_string(port));
  Result r = run(kMca + " live list " + part.url);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(has(r.out, "clientPublish")) << r.out;
  r = run(kMca + " live set " + part.url + " hand.gripper.error_u_mm 4");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "writes are off")) << r.out;
  // a second part on the same port: a clear error
  Result busy = run(std::string(MCA_GRASP_PART) + " --live " + std::to_string(port) + " --duration 1s");
  EXPECT_EQ(busy.code, 1) << busy.out;
  EXPECT_TRUE(has(busy.out, "cannot listen on 127.0.0.1:" + std::to_string(port))) << busy.out;
  EXPECT_EQ(part.stop(), 0) << part.err_text;
}

TEST(LiveCli, NothingListeningAndBadArguments) {
  const int port = free_port();
  Result r = run(kMca + " live list ws://127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "cannot connect to ws://127.0.0.1:" + std::to_string(port))) << r.out;
  EXPECT_TRUE(has(r.out, "refused")) << r.out;
  r = run(kMca + " live get http://127.0.0.1:1");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(has(r.out, "is not a WebSocket URL")) << r.out;
  r = run(kMca + " live");
  EXPECT_EQ(r.code, 2);
  r = run(kMca + " live list");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.out, "usage: mca live list URL")) << r.out;
  r = run(kMca + " live frobnicate ws://127.0.0.1:1");
  EXPECT_EQ(r.code, 2);
  r = run(kMca + " live echo ws://127.0.0.1:1 /x --rate zero");
  EXPECT_EQ(r.code, 2);
  r = run(kMca + " live --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(has(r.out, "echo URL TOPIC")) << r.out;
  r = run(kMca + " run config/grasp_part.yaml --live 70000");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.out, "a port is 0 .. 65535")) << r.out;
}

TEST(LiveCli, LiveConfigBlockErrorsNameFileAndLine) {
  auto check = [](const std::string& block, const std::string& message) {
    std::string f = temp_path("bad_live.yaml");
    std::ofstream(f) << "include: " << MCA_SOURCE_DIR << "/config/grasp_part.yaml\n" << block << "\n";
    Result r = run(kMca + " check " + f);
    EXPECT_EQ(r.code, 1) << block << "\n" << r.out;
    EXPECT_TRUE(has(r.out, f + ":2:")) << block << "\n" << r.out;
    EXPECT_TRUE(has(r.out, message)) << block << "\n" << r.out;
    std::remove(f.c_str());
  };
  check("live: {port: 99999}", "live.port 99999 is out of range (0..65535)");
  check("live: {prot: 8765}", "prot");
  check("live: {bind: localhost}", "live.bind 'localhost' must be a numeric IPv4 or IPv6 address");
  check("live: {rate_hz: 0}", "live.rate_hz 0 is out of range");
  check("live: {allow_writes: maybe}", "live.allow_writes");
  check("live: {max_clients: 17}", "live.max_clients 17 is out of range (1..16)");
  check("live: [1, 2]", "'live'");
  check("live: {bind: abc}", "live.bind 'abc' must be a numeric IPv4 or IPv6 address");
  check("live: {bind: 999.999.999.999}", "live.bind '999.999.999.999' must be a numeric IPv4 or IPv6 address");
  check("live: {bind: '127.0.0.1:80'}", "(without a port: give the port as live.port)");
}

// An IPv6 address that passes the check but cannot be bound (a link-local one without its
// interface) is said as [addr]:port, at the config's place.
TEST(LiveCli, AnIpv6BindThatFailsIsSaidInBracketsWithItsPlace) {
  std::string f = temp_path("v6_live.yaml");
  std::ofstream(f) << "include: " << MCA_SOURCE_DIR << "/config/axis_part.yaml\nlive: {bind: 'fe80::1', port: 0}\n";
  Result r = run(kMca + " run " + f + " --duration 1s");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_TRUE(has(r.out, "[fe80::1]:0")) << r.out;
  EXPECT_TRUE(has(r.out, f + ":2:")) << r.out;
  EXPECT_FALSE(has(r.out, "fe80::1:0")) << r.out;
  std::remove(f.c_str());
}

TEST(LiveCli, FoxgloveClientLibraryAgainstGraspPart) {
  for (const char* pkg : {"@foxglove/ws-protocol", "@foxglove/schemas", "ajv"})
    if (access((kNodeDir + "/node_modules/" + pkg).c_str(), F_OK) != 0)
      FAIL() << "tests/node/node_modules/" << pkg << " is missing: run tools/setup.sh (npm ci in tests/node)";
  const std::string cfg = writable_config();
  Child part(std::string(MCA_GRASP_PART) + " " + cfg + " --duration " + std::to_string(scaled(120L)) + "s" + kQuietOutputs);
  ASSERT_TRUE(part.wait_ready()) << part.err_text;
  Result n = run("node " + kNodeDir + "/check_live.mjs " + part.url);
  EXPECT_EQ(n.code, 0) << n.out;
  EXPECT_TRUE(has(n.out, "node live client: OK")) << n.out;
  EXPECT_TRUE(has(n.out, "contact ended after threshold_counts = 4095")) << n.out;
  EXPECT_EQ(part.stop(), 0) << part.err_text;
  std::remove(cfg.c_str());
}
