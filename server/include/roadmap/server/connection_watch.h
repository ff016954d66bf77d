// Clients that went away (docs/spec.md 11.1): while a query waits for a slot or computes, one thread
// polls the connections of the queries it was given; when a client closes its connection (or nginx
// closes the upstream one because its client left), the query's cancellation flag is set, so the
// admission queue drops the waiter and the planner stops at its next deadline check. Thread-safe.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>

#include "roadmap/core/deadline.h"

namespace roadmap::server {

class ConnectionWatch {
 public:
  ConnectionWatch();
  ~ConnectionWatch();
  ConnectionWatch(const ConnectionWatch&) = delete;
  ConnectionWatch& operator=(const ConnectionWatch&) = delete;

  // Watches the connection while the handle lives. Its flag() is set once the peer has closed.
  class Handle {
   public:
    Handle() = default;
    Handle(ConnectionWatch* w, uint64_t key, CancelFlag flag) : w_(w), key_(key), flag_(std::move(flag)) {}
    Handle(Handle&& o) noexcept : w_(o.w_), key_(o.key_), flag_(std::move(o.flag_)) { o.w_ = nullptr; }
    Handle& operator=(Handle&&) = delete;
    ~Handle() {
      if (w_) w_->unwatch(key_);
    }
    const CancelFlag& flag() const { return flag_; }

   private:
    ConnectionWatch* w_ = nullptr;
    uint64_t key_ = 0;
    CancelFlag flag_ = std::make_shared<std::atomic<bool>>(false);
  };

  // The connection of the request whose peer is remote_addr:remote_port on local_port; a handle that
  // never fires when that socket cannot be found.
  Handle watch(const std::string& remote_addr, int remote_port, int local_port);

 private:
  struct Entry {
    int fd;
    CancelFlag flag;
  };
  void unwatch(uint64_t key);
  void run();

  std::mutex mu_;
  std::condition_variable cv_;
  std::unordered_map<uint64_t, Entry> entries_;
  uint64_t next_key_ = 1;
  bool stop_ = false;
  std::thread thread_;
};

// The socket of this process connected to remote_addr:remote_port from local_port, or -1.
int findConnectionSocket(const std::string& remote_addr, int remote_port, int local_port);

}  // namespace roadmap::server
