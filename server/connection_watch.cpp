#include "roadmap/server/connection_watch.h"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <chrono>
#include <cstdlib>
#include <vector>

namespace roadmap::server {
namespace {

// The address and port of a socket address, as cpp-httplib writes them in Request::remote_addr.
bool addressOf(const sockaddr_storage& a, std::string* addr, int* port) {
  char buf[INET6_ADDRSTRLEN] = {0};
  if (a.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&a);
    if (!inet_ntop(AF_INET, &in->sin_addr, buf, sizeof buf)) return false;
    *port = ntohs(in->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&a);
    if (!inet_ntop(AF_INET6, &in6->sin6_addr, buf, sizeof buf)) return false;
    *port = ntohs(in6->sin6_port);
  } else {
    return false;
  }
  *addr = buf;
  return true;
}

bool matches(int fd, const std::string& remote_addr, int remote_port, int local_port) {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  std::string addr;
  int port = -1;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0 || !addressOf(a, &addr, &port) ||
      port != local_port)
    return false;
  len = sizeof a;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0 || !addressOf(a, &addr, &port)) return false;
  return port == remote_port && addr == remote_addr;
}

}  // namespace

// cpp-httplib 0.11.4 does not hand a handler its socket: the one connected to the request's peer is it.
// A connection's thread keeps its socket for every request of a keep-alive connection, so the last one
// found is tried first.
int findConnectionSocket(const std::string& remote_addr, int remote_port, int local_port) {
  static thread_local int last = -1;
  if (last >= 0 && matches(last, remote_addr, remote_port, local_port)) return last;
  last = -1;
  DIR* d = ::opendir("/proc/self/fd");
  if (!d) return -1;
  const int own = ::dirfd(d);
  while (dirent* e = ::readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const int fd = std::atoi(e->d_name);
    if (fd == own || !matches(fd, remote_addr, remote_port, local_port)) continue;
    last = fd;
    break;
  }
  ::closedir(d);
  return last;
}

ConnectionWatch::ConnectionWatch() : thread_([this] { run(); }) {}

ConnectionWatch::~ConnectionWatch() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

ConnectionWatch::Handle ConnectionWatch::watch(const std::string& remote_addr, int remote_port, int local_port) {
  const int fd = findConnectionSocket(remote_addr, remote_port, local_port);
  if (fd < 0) return Handle();
  auto flag = std::make_shared<std::atomic<bool>>(false);
  uint64_t key;
  {
    std::lock_guard<std::mutex> lock(mu_);
    key = next_key_++;
    entries_.emplace(key, Entry{fd, flag});
  }
  cv_.notify_all();
  return Handle(this, key, flag);
}

// Before the handler returns, so before cpp-httplib closes the socket: a watched fd is never reused.
void ConnectionWatch::unwatch(uint64_t key) {
  std::lock_guard<std::mutex> lock(mu_);
  entries_.erase(key);
}

// Every 20 ms: a peer that closed (FIN: POLLRDHUP; reset: POLLHUP or POLLERR) sets its query's flag.
void ConnectionWatch::run() {
  std::vector<pollfd> fds;
  std::vector<CancelFlag> flags;
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    if (entries_.empty()) {
      cv_.wait(lock, [&] { return stop_ || !entries_.empty(); });
      continue;
    }
    fds.clear();
    flags.clear();
    for (const auto& [key, e] : entries_) {
      if (e.flag->load()) continue;
      fds.push_back({e.fd, static_cast<short>(POLLRDHUP), 0});
      flags.push_back(e.flag);
    }
    // Polled under the lock: unwatch() (and so the socket's close) waits for this zero-timeout poll.
    if (!fds.empty() && ::poll(fds.data(), fds.size(), 0) > 0)
      for (size_t i = 0; i < fds.size(); ++i)
        if (fds[i].revents & (POLLRDHUP | POLLHUP | POLLERR)) flags[i]->store(true);
    cv_.wait_for(lock, std::chrono::milliseconds(20), [&] { return stop_; });
  }
}

}  // namespace roadmap::server
