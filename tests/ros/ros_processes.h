#pragma once
// Processes of a ROS 1 graph for one test, in a network namespace of the test's own that has
// loopback alone (enter_private_network): a master of its own (`roscore -p PORT`, a free port per
// test, ROS_HOME in the test's folder), and the programs that talk to it (the node, `rosbag play`,
// the listener), each started with that master's environment and its output in a log file.
// Every process is ended by its own id, with the processes it started (roscore's rosmaster and
// rosout run in sessions of their own, so they are found by walking /proc's parent links, never by
// name); everything waits with a deadline.

#include <arpa/inet.h>
#include <fcntl.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace seqmatchnet::test {

// Moves this thread, and so every process it starts from now on, into a network namespace of its
// own whose one interface is loopback, brought up. roscpp's XML-RPC servers (the node's, the
// listener's, rosout's) bind 0.0.0.0 whatever ROS_IP says; in there 0.0.0.0 is 127.0.0.1 alone,
// which nothing outside the machine (nor outside the namespace) can reach. "" once in; why not
// when the kernel refuses a namespace (unshare needs CAP_SYS_ADMIN: root, or a container that
// grants it), for the caller to skip rather than run exposed. Throws if the namespace is made but
// is not loopback alone and up. Called again (tests run in one process), it makes a fresh one.
inline std::string enter_private_network() {
  if (::unshare(CLONE_NEWNET) != 0) return std::string("unshare(CLONE_NEWNET): ") + std::strerror(errno);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error(std::string("a socket in the new network namespace: ") + std::strerror(errno));
  ifreq lo{};
  std::strncpy(lo.ifr_name, "lo", IFNAMSIZ - 1);
  bool up = ::ioctl(fd, SIOCGIFFLAGS, &lo) == 0;
  if (up) {
    lo.ifr_flags |= IFF_UP;
    up = ::ioctl(fd, SIOCSIFFLAGS, &lo) == 0;
  }
  const int error = errno;
  ::close(fd);
  if (!up) throw std::runtime_error(std::string("bringing lo up in the new network namespace: ") + std::strerror(error));
  struct if_nameindex* interfaces = ::if_nameindex();
  if (interfaces == nullptr) throw std::runtime_error(std::string("if_nameindex: ") + std::strerror(errno));
  std::string others;
  for (const struct if_nameindex* i = interfaces; i->if_index != 0; ++i) {
    if (std::strcmp(i->if_name, "lo") != 0) others += std::string(" ") + i->if_name;
  }
  ::if_freenameindex(interfaces);
  if (!others.empty()) throw std::runtime_error("the new network namespace has interfaces other than lo:" + others);
  return "";
}

// A TCP port that nothing on 127.0.0.1 listens on now (the kernel's pick for port 0).
inline int free_local_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t size = sizeof(a);
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size) == 0) {
    port = ntohs(a.sin_port);
  }
  ::close(fd);
  return port;
}

// Whether something accepts TCP connections on 127.0.0.1:port.
inline bool local_port_open(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool open = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0;
  ::close(fd);
  return open;
}

// The ids of the processes whose parent is `pid`, and theirs, from /proc.
inline std::vector<pid_t> descendants_of(pid_t pid) {
  std::vector<std::pair<pid_t, pid_t>> parent_of;  // (pid, ppid)
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const size_t close = line.rfind(')');  // the command may hold spaces and parentheses
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    parent_of.emplace_back(static_cast<pid_t>(std::stol(name)), ppid);
  }
  std::vector<pid_t> out, frontier = {pid};
  while (!frontier.empty()) {
    const pid_t p = frontier.back();
    frontier.pop_back();
    for (const auto& [child, parent] : parent_of) {
      if (parent == p) {
        out.push_back(child);
        frontier.push_back(child);
      }
    }
  }
  return out;
}

// One started program. Destroying it ends it (SIGINT, then SIGKILL after a deadline) with
// every process it started.
class Process {
 public:
  Process() = default;
  // Runs argv[0] (looked up on PATH) with `environment` ("NAME=value") added to this process's,
  // stdout and stderr into `log`, standard input /dev/null.
  Process(const std::vector<std::string>& argv, const std::vector<std::string>& environment, const std::string& log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      const int in = ::open("/dev/null", O_RDONLY);
      ::dup2(in, 0);
      ::dup2(out, 1);
      ::dup2(out, 2);
      for (const std::string& e : environment) ::putenv(::strdup(e.c_str()));
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(::strdup(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  Process(Process&& o) noexcept : pid_(o.pid_), status_(o.status_) { o.pid_ = -1; }
  Process& operator=(Process&& o) noexcept {
    if (this != &o) {
      stop();
      pid_ = o.pid_;
      status_ = o.status_;
      o.pid_ = -1;
    }
    return *this;
  }
  ~Process() { stop(); }

  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      status_ = status;
      pid_ = -1;
      return false;
    }
    return true;
  }
  // Waits up to `seconds` for the program to exit; its exit code, or -1 (still running, or
  // ended by a signal).
  int wait(double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (running() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (pid_ > 0) return -1;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  // Sends `signal` to the program alone.
  void signal(int signal) {
    if (pid_ > 0) ::kill(pid_, signal);
  }
  // Ends the program and what it started: `first` (SIGINT: roscore and the node stop cleanly on
  // it; SIGKILL: a crash), then SIGKILL after `grace` seconds for what is still there.
  void stop(int first = SIGINT, double grace = 5) {
    if (pid_ <= 0) return;
    const std::vector<pid_t> children = descendants_of(pid_);
    ::kill(pid_, first);
    if (first == SIGKILL) {
      for (pid_t c : children) ::kill(c, SIGKILL);
    }
    wait(grace);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait(5);
    }
    for (pid_t c : children) ::kill(c, SIGKILL);  // those that outlived their parent's shutdown
  }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
};

// A master of its own for one test: roscore on 127.0.0.1:port, ROS_HOME under `home`.
class RosMaster {
 public:
  RosMaster(const std::filesystem::path& home, int port) : home_(home), port_(port) {
    std::filesystem::create_directories(home_ / "roshome");
  }
  // The environment every program of this graph runs with.
  std::vector<std::string> environment() const {
    return {"ROS_MASTER_URI=" + uri(), "ROS_IP=127.0.0.1", "ROS_HOSTNAME=127.0.0.1",
            "ROS_HOME=" + (home_ / "roshome").string(), "ROSCONSOLE_STDOUT_LINE_BUFFERED=1", "PYTHONUNBUFFERED=1"};
  }
  std::string uri() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }

  // Starts roscore and waits (up to 30 s) until the master answers; false if it did not.
  bool start() {
    roscore_ = Process({"roscore", "-p", std::to_string(port_)}, environment(), (home_ / "roscore.log").string());
    for (int i = 0; i < 300; ++i) {
      if (local_port_open(port_)) return true;
      if (!roscore_.running()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  // Ends roscore with rosmaster and rosout: `signal` SIGKILL is a master that dies.
  void stop(int signal = SIGINT) { roscore_.stop(signal); }

  // Runs `argv` in this graph (see Process).
  Process run(const std::vector<std::string>& argv, const std::string& log_name) const {
    return Process(argv, environment(), (home_ / log_name).string());
  }
  // Runs a short command in this graph and returns its output; "" after `seconds`.
  std::string output_of(const std::string& command, double seconds = 20) const {
    const std::string out = (home_ / "command.out").string();
    std::filesystem::remove(out);
    Process p({"sh", "-c", command}, environment(), out);
    if (p.wait(seconds) < 0) return "";
    std::ifstream in(out);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // Waits (up to `seconds`) until `node` subscribes to `topic`, as `rostopic info` lists it.
  bool wait_for_subscriber(const std::string& topic, const std::string& node, double seconds) const {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string info = output_of("rostopic info " + topic, 10);
      const size_t subscribers = info.find("Subscribers:");
      if (subscribers != std::string::npos && info.find(" " + node + " ", subscribers) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
  }

 private:
  std::filesystem::path home_;
  int port_;
  Process roscore_;
};

}  // namespace seqmatchnet::test
