// LD_PRELOAD shim: a bind() to the wildcard address (0.0.0.0 or ::) binds to one address instead:
// loopback, or the IPv4 address in ADAPTIVE_GUIDE_BIND_IP (the interface the user asked for).
//
// Why: roscpp's XML-RPC server (xmlrpcpp's XmlRpcSocket::bind) always binds INADDR_ANY, whatever
// ROS_IP or ROS_HOSTNAME say (roscpp's own TCPROS server does follow a loopback ROS_IP), and rospy
// binds the wildcard for any ROS_IP but loopback. So the nodes of a graph would each accept
// connections on every interface. scripts/bringup and scripts/launch preload this library into
// every process they start: without --ros-ip every socket listens on loopback, with --ros-ip ADDR
// on ADDR alone (ADAPTIVE_GUIDE_BIND_IP=ADDR), never on the other interfaces.
// Only wildcard binds are changed: a bind to a given address (or to a Unix socket) is untouched.
// An ADAPTIVE_GUIDE_BIND_IP that is not an IPv4 address falls back to loopback (the safe side).
#ifndef _GNU_SOURCE
#define _GNU_SOURCE  // RTLD_NEXT
#endif
#include <arpa/inet.h>
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace {

using BindFn = int (*)(int, const sockaddr*, socklen_t);

BindFn next_bind() {
  // the libc bind() this library hides; looked up once (dlsym is thread-safe)
  static BindFn fn = reinterpret_cast<BindFn>(dlsym(RTLD_NEXT, "bind"));
  return fn;
}

// The IPv4 address (network order) wildcard binds go to: ADAPTIVE_GUIDE_BIND_IP, else loopback;
// read once (a function-local static's initialisation is thread-safe).
in_addr_t bind_ip() {
  static const in_addr_t ip = [] {
    in_addr a{};
    const char* env = std::getenv("ADAPTIVE_GUIDE_BIND_IP");
    if (env != nullptr && inet_pton(AF_INET, env, &a) == 1) {
      return a.s_addr;
    }
    return htonl(INADDR_LOOPBACK);
  }();
  return ip;
}

}  // namespace

extern "C" int bind(int fd, const sockaddr* addr, socklen_t len) {
  BindFn real = next_bind();
  if (real == nullptr) {
    errno = ENOSYS;
    return -1;
  }
  if (addr != nullptr && addr->sa_family == AF_INET && len >= sizeof(sockaddr_in)) {
    sockaddr_in in4;
    std::memcpy(&in4, addr, sizeof(in4));
    if (in4.sin_addr.s_addr == htonl(INADDR_ANY)) {
      in4.sin_addr.s_addr = bind_ip();
      return real(fd, reinterpret_cast<const sockaddr*>(&in4), sizeof(in4));
    }
  } else if (addr != nullptr && addr->sa_family == AF_INET6 && len >= sizeof(sockaddr_in6)) {
    sockaddr_in6 in6;
    std::memcpy(&in6, addr, sizeof(in6));
    if (std::memcmp(&in6.sin6_addr, &in6addr_any, sizeof(in6addr_any)) == 0) {
      const in_addr_t ip = bind_ip();
      if (ip == htonl(INADDR_LOOPBACK)) {
        in6.sin6_addr = in6addr_loopback;
      } else {  // the IPv4 address as ::ffff:a.b.c.d (an IPv6 socket that also takes IPv4)
        std::memset(&in6.sin6_addr, 0, sizeof(in6.sin6_addr));
        in6.sin6_addr.s6_addr[10] = 0xff;
        in6.sin6_addr.s6_addr[11] = 0xff;
        std::memcpy(&in6.sin6_addr.s6_addr[12], &ip, sizeof(ip));
      }
      return real(fd, reinterpret_cast<const sockaddr*>(&in6), sizeof(in6));
    }
  }
  return real(fd, addr, len);
}
