// The --metrics-listen endpoint: a minimal plain-HTTP/1.1 server on its own port that answers
// "GET /metrics" with `render()` as text/plain; version=0.0.4 (Prometheus), anything else 404
// (405 for another method). One connection at a time, "Connection: close", a request must
// arrive within 5 s and fit 8 KiB. Not for the public network: bind it to loopback or the pod
// network only (docs/api.md "Metrics").
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "absl/status/statusor.h"

namespace shellsmooth::server {

class MetricsEndpoint {
 public:
  // Binds `listen` ("HOST:PORT", or "PORT" for 127.0.0.1:PORT; port 0 picks a free one) and
  // serves on a thread of its own. FAILED_PRECONDITION naming the address when it cannot bind.
  static absl::StatusOr<std::unique_ptr<MetricsEndpoint>> Start(
      const std::string& listen, std::function<std::string()> render);
  ~MetricsEndpoint();  // stops serving

  // "HOST:PORT" actually bound.
  const std::string& address() const { return address_; }

 private:
  MetricsEndpoint(int fd, std::string address, std::function<std::string()> render);
  void Serve();
  void Answer(int client);

  const int fd_;
  const std::string address_;
  const std::function<std::string()> render_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace shellsmooth::server
