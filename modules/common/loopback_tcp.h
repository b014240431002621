// TCP on 127.0.0.1 the way the device simulators (the WSG 50's, the DSACON32's) and
// tools/robot_sim serve their protocols: a listening socket bound to loopback only (port 0
// picks a free one) and clients taken one at a time, without Nagle's delay. Header only and
// private to the module libraries' sources (no installed header includes it).
#pragma once
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace mca::device {

struct LoopbackListener {
  int fd = -1;
  int port = 0;  // the bound one (the free one picked for port 0)
};

// Listens on 127.0.0.1:port. Throws std::runtime_error("<prefix>cannot listen on
// 127.0.0.1:PORT: <reason>") and leaves nothing open when it cannot.
inline LoopbackListener listen_loopback(int port, int backlog, const std::string& prefix = "") {
  LoopbackListener l;
  l.fd = socket(AF_INET, SOCK_STREAM, 0);
  if (l.fd < 0) throw std::runtime_error(prefix + "socket: " + std::strerror(errno));
  int one = 1;
  setsockopt(l.fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(uint16_t(port));
  if (bind(l.fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(l.fd, backlog) != 0) {
    const int err = errno;
    close(l.fd);
    throw std::runtime_error(prefix + "cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(err));
  }
  socklen_t len = sizeof a;
  getsockname(l.fd, reinterpret_cast<sockaddr*>(&a), &len);
  l.port = ntohs(a.sin_port);
  return l;
}

// Waits up to timeout_ms for a client of `listen_fd`; its socket (TCP_NODELAY set), or -1.
inline int accept_client(int listen_fd, int timeout_ms) {
  pollfd p{listen_fd, POLLIN, 0};
  if (poll(&p, 1, timeout_ms) <= 0) return -1;
  const int fd = accept(listen_fd, nullptr, nullptr);
  if (fd < 0) return -1;
  int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

}  // namespace mca::device
