// A minimal HTTP/1.1 server on 127.0.0.1 for tests of network backends: it accepts connections
// on an ephemeral loopback port, reads one request per connection (Content-Length bodies) and
// answers from a handler. Bounded: it serves at most `max_requests` and stops with the object.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace swan::testing {

struct FakeHttpRequest {
  std::string method;
  std::string path;
  std::string body;
};

struct FakeHttpResponse {
  int status = 200;
  std::string body;
  std::string content_type = "application/json";
};

class FakeHttpServer {
 public:
  using Handler = std::function<FakeHttpResponse(const FakeHttpRequest&)>;

  explicit FakeHttpServer(Handler handler, int max_requests = 100)
      : handler_(std::move(handler)), max_requests_(max_requests) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    ::listen(fd_, 8);
    socklen_t len = sizeof(addr);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { Serve(); });
  }
  ~FakeHttpServer() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  FakeHttpServer(const FakeHttpServer&) = delete;
  FakeHttpServer& operator=(const FakeHttpServer&) = delete;

  [[nodiscard]] std::string Url(const std::string& path) const {
    return "http://127.0.0.1:" + std::to_string(port_) + path;
  }
  [[nodiscard]] std::vector<FakeHttpRequest> Requests() const {
    const std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  void Serve() {
    int served = 0;
    while (!stop_ && served < max_requests_) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int client = ::accept(fd_, nullptr, nullptr);
      if (client < 0) continue;
      ++served;
      FakeHttpRequest request;
      if (Read(client, request)) {
        {
          const std::lock_guard lock(mutex_);
          requests_.push_back(request);
        }
        const FakeHttpResponse response = handler_(request);
        const std::string out = "HTTP/1.1 " + std::to_string(response.status) +
                                " X\r\nContent-Type: " + response.content_type +
                                "\r\nContent-Length: " + std::to_string(response.body.size()) +
                                "\r\nConnection: close\r\n\r\n" + response.body;
        std::size_t sent = 0;
        while (sent < out.size()) {
          const ssize_t n = ::send(client, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
          if (n <= 0) break;
          sent += static_cast<std::size_t>(n);
        }
      }
      ::close(client);
    }
  }

  static bool Read(int client, FakeHttpRequest& request) {
    std::string data;
    char buf[4096];
    std::size_t header_end = std::string::npos;
    std::size_t content_length = 0;
    for (int polls = 0; polls < 100; ++polls) {  // at most ~5 s per request
      pollfd p{client, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::recv(client, buf, sizeof(buf), 0);
      if (n <= 0) break;
      data.append(buf, static_cast<std::size_t>(n));
      if (header_end == std::string::npos) {
        header_end = data.find("\r\n\r\n");
        if (header_end != std::string::npos) {
          const std::string head = data.substr(0, header_end);
          const auto sp1 = head.find(' ');
          const auto sp2 = head.find(' ', sp1 + 1);
          request.method = head.substr(0, sp1);
          request.path = head.substr(sp1 + 1, sp2 - sp1 - 1);
          std::string lower;
          for (char c : head) lower.push_back(static_cast<char>(std::tolower(c)));
          const auto cl = lower.find("content-length:");
          if (cl != std::string::npos) content_length = std::stoul(head.substr(cl + 15));
        }
      }
      if (header_end != std::string::npos && data.size() >= header_end + 4 + content_length) {
        request.body = data.substr(header_end + 4, content_length);
        return true;
      }
    }
    return false;
  }

  Handler handler_;
  int max_requests_;
  int fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<FakeHttpRequest> requests_;
  std::thread thread_;
};

}  // namespace swan::testing
