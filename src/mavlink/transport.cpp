#include "uav_indoor_nav/mavlink/transport.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>

namespace uav_indoor_nav {
namespace mavlink {
namespace {

std::string errnoText(const std::string& what) { return what + ": " + std::strerror(errno); }

bool resolve(const std::string& host, int port, sockaddr_in* out, std::string* error) {
  std::memset(out, 0, sizeof(*out));
  out->sin_family = AF_INET;
  out->sin_port = htons(static_cast<uint16_t>(port));
  if (host.empty()) {
    out->sin_addr.s_addr = htonl(INADDR_ANY);
    return true;
  }
  if (inet_pton(AF_INET, host.c_str(), &out->sin_addr) == 1) return true;
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) {
    *error = "cannot resolve host '" + host + "'";
    return false;
  }
  out->sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return true;
}

// Base: a file descriptor plus a self-pipe to interrupt poll().
class FdTransport : public Transport {
 public:
  FdTransport() {
    if (pipe(wake_) != 0) wake_[0] = wake_[1] = -1;
  }
  ~FdTransport() override {
    FdTransport::close();
    if (wake_[0] >= 0) ::close(wake_[0]);
    if (wake_[1] >= 0) ::close(wake_[1]);
  }
  bool isOpen() const override { return fd_ >= 0; }
  void close() override {
    std::lock_guard<std::mutex> lock(write_mutex_);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void interrupt() override {
    const char c = 1;
    if (wake_[1] >= 0 && ::write(wake_[1], &c, 1) < 0) {
    }
  }
  int read(uint8_t* buf, int size, int timeout_ms, std::string* error) override {
    if (fd_ < 0) {
      *error = "not open";
      return -1;
    }
    pollfd p[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    const int r = poll(p, 2, timeout_ms);
    if (r < 0) {
      if (errno == EINTR) return 0;
      *error = errnoText("poll");
      return -1;
    }
    if (p[1].revents & POLLIN) {
      char drain[16];
      if (::read(wake_[0], drain, sizeof(drain)) < 0) {
      }
      return 0;
    }
    if (r == 0) return 0;
    if (p[0].revents & (POLLERR | POLLNVAL)) {
      *error = "device error or hang-up (unplugged?)";
      close();
      return -1;
    }
    return readReady(buf, size, (p[0].revents & POLLHUP) != 0, error);
  }

 protected:
  virtual int readReady(uint8_t* buf, int size, bool hangup, std::string* error) = 0;
  int fd_{-1};
  int wake_[2]{-1, -1};
  std::mutex write_mutex_;
};

class UdpTransport : public FdTransport {
 public:
  explicit UdpTransport(const Endpoint& e) : e_(e) {}
  bool open(std::string* error) override {
    close();
    sockaddr_in bind_addr;
    if (!resolve(e_.bind_host, e_.bind_port, &bind_addr, error)) return false;
    if (!e_.remote_host.empty()) {
      if (!resolve(e_.remote_host, e_.remote_port, &peer_, error)) return false;
      have_peer_ = true;
    }
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) {
      *error = errnoText("socket");
      return false;
    }
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    if (bind(fd, reinterpret_cast<sockaddr*>(&bind_addr), sizeof(bind_addr)) != 0) {
      *error = errnoText("bind " + e_.toString());
      ::close(fd);
      return false;
    }
    fd_ = fd;
    return true;
  }
  bool write(const std::vector<uint8_t>& frame) override {
    std::lock_guard<std::mutex> lock(write_mutex_);
    if (fd_ < 0 || !have_peer_) return false;
    return sendto(fd_, frame.data(), frame.size(), 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof(peer_)) ==
           static_cast<ssize_t>(frame.size());
  }

 protected:
  int readReady(uint8_t* buf, int size, bool, std::string* error) override {
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t n = recvfrom(fd_, buf, size, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR || errno == ECONNREFUSED) return 0;
      *error = errnoText("recvfrom");
      return -1;
    }
    if (e_.remote_host.empty()) {  // reply to whoever spoke last
      std::lock_guard<std::mutex> lock(write_mutex_);
      peer_ = from;
      have_peer_ = true;
    }
    return static_cast<int>(n);
  }

 private:
  Endpoint e_;
  sockaddr_in peer_{};
  bool have_peer_{false};
};

speed_t baudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: return B0;
  }
}

class SerialTransport : public FdTransport {
 public:
  explicit SerialTransport(const Endpoint& e) : e_(e) {}
  bool open(std::string* error) override {
    close();
    const speed_t speed = baudConstant(e_.baud);
    if (speed == B0) {
      *error = "baud rate " + std::to_string(e_.baud) + " is not a standard termios rate";
      return false;
    }
    const int fd = ::open(e_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
      *error = errnoText("open " + e_.device);
      return false;
    }
    termios t{};
    if (tcgetattr(fd, &t) != 0) {
      *error = errnoText("tcgetattr " + e_.device);
      ::close(fd);
      return false;
    }
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~CRTSCTS;
    cfsetispeed(&t, speed);
    cfsetospeed(&t, speed);
    if (tcsetattr(fd, TCSANOW, &t) != 0) {
      *error = errnoText("tcsetattr " + e_.device);
      ::close(fd);
      return false;
    }
    fd_ = fd;
    return true;
  }
  bool write(const std::vector<uint8_t>& frame) override {
    std::lock_guard<std::mutex> lock(write_mutex_);
    if (fd_ < 0) return false;
    // Non-blocking: a full buffer drops the frame rather than stalling the sender.
    return ::write(fd_, frame.data(), frame.size()) == static_cast<ssize_t>(frame.size());
  }

 protected:
  int readReady(uint8_t* buf, int size, bool hangup, std::string* error) override {
    const ssize_t n = ::read(fd_, buf, size);
    if (n > 0) return static_cast<int>(n);
    if (n < 0 && (errno == EAGAIN || errno == EINTR) && !hangup) return 0;
    // EOF, EIO or a hang-up: the device went away (USB unplugged, pty closed).
    *error = n < 0 ? errnoText("read " + e_.device) : "device " + e_.device + " hung up";
    close();
    return -1;
  }

 private:
  Endpoint e_;
};

}  // namespace

std::unique_ptr<Transport> makeTransport(const Endpoint& endpoint) {
  if (endpoint.kind == Endpoint::Kind::Serial) return std::make_unique<SerialTransport>(endpoint);
  return std::make_unique<UdpTransport>(endpoint);
}

}  // namespace mavlink
}  // namespace uav_indoor_nav
