// Hostile clients and frames against the live server: each gets a status error or a close,
// never a crash, and the server serves the next client as before. Loopback, bounded in time.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <thread>

#include "live_support.h"
#include "mca/live_protocol.h"

using namespace mca;
using namespace mca::test;
using Clock = std::chrono::steady_clock;

namespace {

enum class Expect { kStatus, kClose, kEither };

struct Case {
  std::string name;
  bool binary;
  std::string frame;
  Expect expect;
};

std::string bin(std::initializer_list<int> bytes) {
  std::string s;
  for (int b : bytes) s += char(b);
  return s;
}

std::vector<Case> cases() {
  std::vector<Case> c = {
      {"not JSON", false, "{op: subscribe", Expect::kStatus},
      {"empty text", false, "", Expect::kStatus},
      {"a JSON array", false, "[1,2,3]", Expect::kStatus},
      {"a JSON string", false, "\"subscribe\"", Expect::kStatus},
      {"no op", false, R"({"subscriptions":[]})", Expect::kStatus},
      {"op is a number", false, R"({"op":7})", Expect::kStatus},
      {"unknown op", false, R"({"op":"launchMissiles"})", Expect::kStatus},
      {"unknown op, 100 KB name", false, "{\"op\":\"" + std::string(100000, 'x') + "\"}", Expect::kStatus},
      {"invalid UTF-8 in op", false, "{\"op\":\"\xff\xfe\"}", Expect::kClose},  // WebSocket: 1007
      {"subscribe without subscriptions", false, R"({"op":"subscribe"})", Expect::kStatus},
      {"subscriptions not an array", false, R"({"op":"subscribe","subscriptions":{"id":1}})", Expect::kStatus},
      {"negative subscription id", false, R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", Expect::kStatus},
      {"subscription id beyond u32", false, R"({"op":"subscribe","subscriptions":[{"id":1099511627776,"channelId":1}]})", Expect::kStatus},
      {"channel id a string", false, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":"1"}]})", Expect::kStatus},
      {"unknown channel", false, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":999999}]})", Expect::kStatus},
      {"duplicate subscription id", false,
       R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":1},{"id":5,"channelId":2}]})", Expect::kStatus},
      {"2000 subscriptions", false, [] {
         std::string s = R"({"op":"subscribe","subscriptions":[)";
         for (int i = 0; i < 2000; ++i) s += std::string(i ? "," : "") + "{\"id\":" + std::to_string(i) + ",\"channelId\":1}";
         return s + "]}";
       }(), Expect::kStatus},
      {"unsubscribe unknown", false, R"({"op":"unsubscribe","subscriptionIds":[42]})", Expect::kStatus},
      {"unsubscribe ids not numbers", false, R"({"op":"unsubscribe","subscriptionIds":["a",null,{}]})", Expect::kStatus},
      {"getParameters names not an array", false, R"({"op":"getParameters","parameterNames":"g.m.gain","id":"1"})", Expect::kStatus},
      {"getParameters names numbers", false, R"({"op":"getParameters","parameterNames":[1,2],"id":"1"})", Expect::kStatus},
      {"getParameters unknown name", false, R"({"op":"getParameters","parameterNames":["../../etc/passwd"]})", Expect::kStatus},
      {"setParameters not an array", false, R"({"op":"setParameters","parameters":"x","id":"s"})", Expect::kStatus},
      {"setParameters value an object", false, R"({"op":"setParameters","parameters":[{"name":"g.m.gain","value":{"a":1}}]})", Expect::kStatus},
      {"setParameters NaN-ish huge", false, R"({"op":"setParameters","parameters":[{"name":"g.m.gain","value":1e400}]})", Expect::kStatus},
      {"setParameters name missing", false, R"({"op":"setParameters","parameters":[{"value":1}]})", Expect::kStatus},
      {"setParameters static", false, R"({"op":"setParameters","parameters":[{"name":"g.m.size","value":9}]})", Expect::kStatus},
      {"advertise garbage", false, R"({"op":"advertise","channels":[{"id":"x"}]})", Expect::kStatus},
      {"advertise to an output", false, R"({"op":"advertise","channels":[{"id":1,"topic":"/g/m/so","encoding":"json"}]})", Expect::kStatus},
      {"advertise with cdr", false, R"({"op":"advertise","channels":[{"id":1,"topic":"/g/m/ci","encoding":"cdr"}]})", Expect::kStatus},
      {"unadvertise unknown", false, R"({"op":"unadvertise","channelIds":[77]})", Expect::kStatus},
      {"JSON nested 100000 deep", false, std::string(100000, '[') + std::string(100000, ']'), Expect::kStatus},
      {"object nested 10000 deep", false, [] {
         std::string s;
         for (int i = 0; i < 10000; ++i) s += "{\"a\":";
         s += "1";
         for (int i = 0; i < 10000; ++i) s += "}";
         return s;
       }(), Expect::kStatus},
      {"frame over 1 MiB", false, "{\"op\":\"" + std::string(live::kMaxFrameBytes + 10, 'a') + "\"}", Expect::kClose},
      {"binary frame over 1 MiB", true, std::string(live::kMaxFrameBytes + 1, '\x01'), Expect::kClose},
      {"empty binary", true, "", Expect::kStatus},
      {"binary unknown opcode", true, bin({0x99, 1, 2, 3}), Expect::kStatus},
      {"binary message data too short", true, bin({0x01, 1}), Expect::kStatus},
      {"binary message data unknown channel", true, bin({0x01, 9, 0, 0, 0, '{', '}'}), Expect::kStatus},
      {"binary garbage", true, bin({0xde, 0xad, 0xbe, 0xef, 0, 0, 0, 0, 0xff}), Expect::kStatus},
  };
  return c;
}

// What became of a hostile frame: "status: MESSAGE", "closed: WHY" or "nothing".
std::string outcome(LiveClient& c) {
  try {
    json s = next_status(c, milliseconds(3000));
    if (s.is_object()) return "status: " + s.value("message", "");
    if (!c.open()) return "closed";
    return "nothing";
  } catch (const LiveError& e) {
    return std::string("closed: ") + e.what();
  }
}

// A raw TCP connection to the server's port.
int raw_connect(int port) {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(uint16_t(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Sends all of `data`; false if the peer is gone (EPIPE or ECONNRESET, never a SIGPIPE: a
// server that refused a connection and closed it must fail the write, not end the test).
bool send_all(int fd, const std::string& data) {
  size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::send(fd, data.data() + off, data.size() - off, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    off += size_t(n);
  }
  return true;
}

// Reads until the peer closes (true) or `timeout` passes (false); the bytes go to `got`.
bool wait_closed(int fd, milliseconds timeout, std::string* got = nullptr) {
  const auto end = Clock::now() + timeout;
  char buf[4096];
  while (Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    int left = int(std::chrono::duration_cast<milliseconds>(end - Clock::now()).count());
    if (poll(&p, 1, std::max(1, left)) <= 0) continue;
    ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return true;
    if (got) got->append(buf, size_t(n));
  }
  return false;
}

// Reads until `text` arrived (or 5 s passed).
void read_until_text(int fd, const std::string& text, std::string& got) {
  const auto end = Clock::now() + std::chrono::seconds(5);
  char buf[65536];
  while (got.find(text) == std::string::npos && Clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 100) > 0) {
      ssize_t n = read(fd, buf, sizeof buf);
      if (n <= 0) break;
      got.append(buf, size_t(n));
    }
  }
}

struct Server {
  std::unique_ptr<Part> part = probe_part("hostile");
  std::unique_ptr<LiveServer> server;
  Server() {
    server = std::make_unique<LiveServer>(*part, loopback(true));
    part->start();
    server->start();
  }
  ~Server() {
    server->stop();
    part->stop();
  }
  // A well-behaved client still gets everything.
  void still_serves() {
    LiveClient c(server->url());
    ASSERT_FALSE(c.channels().empty());
    uint32_t sub = c.subscribe(c.find("/g/m/so")->id);
    EXPECT_TRUE(read_until(c, milliseconds(3000), [&](const LiveMessage& m) {
      LiveData d;
      return parse_data(m, d) && d.subscription == sub;
    }));
    EXPECT_EQ(c.get_parameters({"g.m.gain"})[0].value, LiveValue(1.0));
  }
};

}  // namespace

TEST(LiveHostile, EveryBadFrameGetsAStatusOrACloseAndTheServerGoesOn) {
  Server s;
  auto list = cases();
  ASSERT_GE(list.size(), 20u);
  for (const Case& k : list) {
    SCOPED_TRACE(k.name);
    LiveClient c(s.server->url());
    if (k.binary) c.send_binary(k.frame);
    else c.send_text(k.frame);
    const std::string got = outcome(c);
    switch (k.expect) {
      case Expect::kStatus: EXPECT_EQ(got.rfind("status: ", 0), 0u) << got; break;
      case Expect::kClose: EXPECT_EQ(got.rfind("closed", 0), 0u) << got; break;
      case Expect::kEither: EXPECT_NE(got, "nothing"); break;
    }
  }
  EXPECT_DOUBLE_EQ(static_cast<LiveProbe&>(s.part->get("g.m")).gain(), 1.0);  // nothing was set
  s.still_serves();
}

TEST(LiveHostile, RawConnectionsNotSpeakingWebSocket) {
  Server s;
  const int port = s.server->port();
  {  // not HTTP at all
    int fd = raw_connect(port);
    ASSERT_GE(fd, 0);
    std::string junk(5000, '\x17');
    ASSERT_TRUE(send_all(fd, junk));
    EXPECT_TRUE(wait_closed(fd, milliseconds(5000)));
    close(fd);
  }
  {  // plain HTTP GET: 400 with a sentence
    int fd = raw_connect(port);
    std::string req = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
    ASSERT_TRUE(send_all(fd, req));
    std::string got;
    EXPECT_TRUE(wait_closed(fd, milliseconds(5000), &got));
    EXPECT_NE(got.find("400"), std::string::npos) << got;
    EXPECT_NE(got.find("Foxglove WebSocket server"), std::string::npos) << got;
    close(fd);
  }
  {  // an HTTP header of 100 KB
    int fd = raw_connect(port);
    std::string req = "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(100000, 'b') + "\r\n\r\n";
    (void)send_all(fd, req);  // the server may close before all of it went
    EXPECT_TRUE(wait_closed(fd, milliseconds(5000)));
    close(fd);
  }
  {  // half a handshake, then gone
    int fd = raw_connect(port);
    std::string req = "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\n";
    ASSERT_TRUE(send_all(fd, req));
    close(fd);
  }
  {  // a WebSocket handshake, then half a frame header, then gone (vanishing mid-frame)
    int fd = raw_connect(port);
    std::string req =
        "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
    ASSERT_TRUE(send_all(fd, req));
    std::string got;
    read_until_text(fd, "advertise", got);
    EXPECT_NE(got.find("101"), std::string::npos);
    EXPECT_NE(got.find("serverInfo"), std::string::npos);
    std::string half = bin({0x81, 0xfe, 0x10});  // masked text, 16-bit length, one byte of it
    ASSERT_TRUE(send_all(fd, half));
    close(fd);
  }
  {  // an unmasked client frame (a protocol violation): closed
    LiveClient c(s.server->url());  // (our client masks; this one does not)
    int fd = raw_connect(port);
    std::string req =
        "GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n";
    ASSERT_TRUE(send_all(fd, req));
    std::string got;
    read_until_text(fd, "advertise", got);  // frames only after the handshake's answer
    std::string frame = bin({0x81, 0x02, '{', '}'});
    ASSERT_TRUE(send_all(fd, frame));
    EXPECT_TRUE(wait_closed(fd, milliseconds(5000)));
    close(fd);
  }
  {  // a flood of 60 connections that say nothing: the server still serves
    std::vector<int> fds;
    for (int i = 0; i < 60; ++i) {
      int fd = raw_connect(port);
      if (fd >= 0) fds.push_back(fd);
    }
    s.still_serves();
    for (int fd : fds) close(fd);
  }
  s.still_serves();
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (s.server->clients() > 0 && Clock::now() < end) std::this_thread::yield();
  EXPECT_EQ(s.server->clients(), 0u) << "connections not cleaned up";
}

TEST(LiveHostile, ClientsVanishingWhileSubscribedToEverything) {
  Server s;
  for (int round = 0; round < 10; ++round) {
    LiveClient c(s.server->url());
    for (const auto& ch : c.channels()) c.subscribe(ch.id);
    LiveMessage m;
    c.next(m, milliseconds(50));
    // destroyed without a close handshake: the socket just goes
  }
  s.still_serves();
}

// Fifty clients at once against max_clients 16: each one gets a working session (serverInfo
// and advertise came) or an HTTP 503 before the upgrade; none is upgraded and then closed, none
// goes unanswered.
TEST(LiveHostile, FiftyClientsAtOnceGetA503OrAWorkingSession) {
  Server s;
  constexpr int kClients = 50;
  std::vector<std::unique_ptr<LiveClient>> kept(kClients);
  std::vector<std::string> errors(kClients);
  std::atomic<int> ready{0};
  std::vector<std::thread> ts;
  for (int i = 0; i < kClients; ++i)
    ts.emplace_back([&, i] {
      ready.fetch_add(1);
      while (ready.load() < kClients) std::this_thread::yield();  // all at once
      try {
        kept[i] = std::make_unique<LiveClient>(s.server->url(), milliseconds(20000));
      } catch (const LiveError& e) {
        errors[i] = e.what();
      }
    });
  for (auto& t : ts) t.join();
  int served = 0, refused = 0;
  for (int i = 0; i < kClients; ++i) {
    if (kept[i]) {
      EXPECT_TRUE(kept[i]->open()) << "client " << i;
      served += kept[i]->open();
    } else if (errors[i].find("HTTP 503") != std::string::npos) {
      ++refused;
    } else {
      ADD_FAILURE() << "client " << i << ": neither served nor refused with 503: " << errors[i];
    }
  }
  EXPECT_EQ(served + refused, kClients);
  EXPECT_GE(served, 1);
  EXPECT_LE(served, 16);
  EXPECT_EQ(s.server->clients(), size_t(served));
}

// The same with raw connections, made so that the server reads many upgrade requests before
// any upgrade is done: every request but its last byte first, then frames that keep the
// server's one thread parsing (a session of its own sends them), and the last bytes while it
// parses, so that the requests complete together. Each is answered 101 with the serverInfo
// next, or 503; none is upgraded and then closed (1013), none goes without an answer (also
// those beyond the 32 connections in their handshake); the upgraded ones and the busy session
// stay within max_clients (16).
TEST(LiveHostile, FiftyRawUpgradesAtOnceGetA503OrAWorkingSession) {
  Server s;
  LiveClient busy(s.server->url());
  constexpr int kClients = 50;
  std::vector<int> fds;
  for (int i = 0; i < kClients; ++i) {
    fds.push_back(raw_connect(s.server->port()));
    ASSERT_GE(fds.back(), 0);
  }
  const std::string req =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
      "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
  // Beyond the 32 in their handshake the oldest are answered 503 and closed at once, maybe
  // before their request is sent: a write to those may fail; the 503 is still there to read.
  std::vector<bool> write_failed(kClients, false);
  for (int i = 0; i < kClients; ++i)
    write_failed[size_t(i)] = !send_all(fds[size_t(i)], req.substr(0, req.size() - 1));
  std::string heavy = R"({"op":"unsubscribe","subscriptionIds":[)";  // about 0.9 MB to parse
  for (int i = 0; heavy.size() < 900000; ++i) heavy += std::to_string(1000000 + i) + ",";
  heavy.back() = ']';
  heavy += "}";
  for (int k = 0; k < 4; ++k) busy.send_text(heavy);
  for (int i = 0; i < kClients; ++i)
    if (!write_failed[size_t(i)]) write_failed[size_t(i)] = !send_all(fds[size_t(i)], "\n");
  int served = 0, refused = 0;
  for (int i = 0; i < kClients; ++i) {
    std::string got;
    read_until_text(fds[size_t(i)], "\r\n\r\n", got);
    const size_t head = got.find("\r\n\r\n");
    if (got.rfind("HTTP/1.1 503", 0) == 0) {
      ++refused;
    } else if (write_failed[size_t(i)]) {
      ADD_FAILURE() << "client " << i << ": its request could not be sent and no 503 came: '" << got.substr(0, 80) << "'";
    } else if (got.rfind("HTTP/1.1 101", 0) == 0 && head != std::string::npos) {
      const auto end = Clock::now() + std::chrono::seconds(10);  // the first frame after the headers
      char buf[4096];
      while (got.size() < head + 5 && Clock::now() < end) {
        pollfd p{fds[size_t(i)], POLLIN, 0};
        if (poll(&p, 1, 100) <= 0) continue;
        ssize_t n = read(fds[size_t(i)], buf, sizeof buf);
        if (n <= 0) break;
        got.append(buf, size_t(n));
      }
      const int opcode = got.size() > head + 4 ? got[head + 4] & 0x0F : -1;
      if (opcode == 0x1) ++served;  // a text frame: the serverInfo
      else ADD_FAILURE() << "client " << i << ": upgraded, then frame opcode " << opcode << " (8: closed)";
    } else {
      ADD_FAILURE() << "client " << i << ": neither 101 nor 503: '" << got.substr(0, 80) << "'";
    }
  }
  EXPECT_EQ(served + refused, kClients);
  EXPECT_GE(served, 1);
  EXPECT_LE(served, 15) << "beside the busy session";
  EXPECT_LE(s.server->clients(), 16u);
  EXPECT_TRUE(busy.open());
  for (int fd : fds) close(fd);
  const auto end = Clock::now() + std::chrono::seconds(10);  // the server notices the closed ones
  while (s.server->clients() > 1 && Clock::now() < end) std::this_thread::yield();
  EXPECT_EQ(s.server->clients(), 1u) << "only the busy session is left";
  s.still_serves();
}
