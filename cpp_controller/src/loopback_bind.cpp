// LD_PRELOAD shim: a bind() to the wildcard address (0.0.0.0 or ::) binds to loopback instead.
//
// Why: roscpp's XML-RPC server (xmlrpcpp's XmlRpcSocket::bind) always binds INADDR_ANY, whatever
// ROS_IP or ROS_HOSTNAME say (roscpp's own TCPROS server does follow a loopback ROS_IP). So the
// C++ nodes of a graph (roscore's rosout, robot_state_publisher, rviz) would each accept
// connections from the network. scripts/bringup and scripts/launch preload this library into
// every process they start unless the user asks for a network interface (--ros-ip).
// Only wildcard binds are changed: a bind to a given address (or to a Unix socket) is untouched.
#ifndef _GNU_SOURCE
#define _GNU_SOURCE  // RTLD_NEXT
#endif
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>

namespace {

using BindFn = int (*)(int, const sockaddr*, socklen_t);

BindFn next_bind() {
  // the libc bind() this library hides; looked up once (dlsym is thread-safe)
  static BindFn fn = reinterpret_cast<BindFn>(dlsym(RTLD_NEXT, "bind"));
  return fn;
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
      in4.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      return real(fd, reinterpret_cast<const sockaddr*>(&in4), sizeof(in4));
    }
  } else if (addr != nullptr && addr->sa_family == AF_INET6 && len >= sizeof(sockaddr_in6)) {
    sockaddr_in6 in6;
    std::memcpy(&in6, addr, sizeof(in6));
    if (std::memcmp(&in6.sin6_addr, &in6addr_any, sizeof(in6addr_any)) == 0) {
      in6.sin6_addr = in6addr_loopback;
      return real(fd, reinterpret_cast<const sockaddr*>(&in6), sizeof(in6));
    }
  }
  return real(fd, addr, len);
}
