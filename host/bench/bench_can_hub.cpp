// bench_can_hub [N]: cost of the simulated CAN bus (host/softgrasp/can/can_hub.hpp). Median
// one-way time of one frame from a sim: node through the in-process hub to another node,
// against the baseline of the same SLCAN datagram sent directly between two Unix sockets in the
// same run (the hub's floor: two socket hops instead of one), and the ratio. Medians of N
// frames (default 2000); these machines are shared and noisy, so read the ratio.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/can_hub.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

int bound_socket(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path.c_str());
  unlink(path.c_str());
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) std::perror("bind");
  return fd;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 2000;
  char tmpl[] = "/tmp/sg_bench_can_XXXXXX";
  const std::string dir = mkdtemp(tmpl);

  // Baseline: one datagram hop between two bound sockets.
  std::vector<double> direct_us;
  {
    const int a = bound_socket(dir + "/a"), b = bound_socket(dir + "/b");
    sockaddr_un to{};
    to.sun_family = AF_UNIX;
    std::snprintf(to.sun_path, sizeof to.sun_path, "%s/b", dir.c_str());
    const char line[] = "t1014AABBCCDD\r";
    char buf[64];
    for (int i = 0; i < n; ++i) {
      const auto t0 = Clock::now();
      sendto(a, line, sizeof line - 1, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
      recv(b, buf, sizeof buf, 0);
      direct_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    close(a);
    close(b);
    unlink((dir + "/a").c_str());
    unlink((dir + "/b").c_str());
  }

  // Through the hub (its own thread), node to node with the production client.
  std::vector<double> hub_us;
  {
    softgrasp::HubOptions o;
    o.name = "bench";
    o.dir = dir;
    softgrasp::CanHub hub(o);
    std::atomic<bool> stop{false};
    std::thread th([&] { hub.run(stop); });
    auto a = softgrasp::open_can_bus("sim:" + dir + "/bench"), b = softgrasp::open_can_bus("sim:" + dir + "/bench");
    while (hub.stats().clients < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    softgrasp::CanFrame f{};
    f.id = 0x101;
    f.dlc = 4;
    for (int i = 0; i < n; ++i) {
      const auto t0 = Clock::now();
      a->send(f, 100);
      softgrasp::CanFrame g{};
      if (b->receive(g, 1000) != softgrasp::CanStatus::kOk) { std::fprintf(stderr, "frame %d lost\n", i); break; }
      hub_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    a.reset();
    b.reset();
    stop = true;
    th.join();
  }
  rmdir(dir.c_str());
  const double d = median(direct_us), h = median(hub_us);
  std::printf("sim CAN bus, one frame node -> node, median of %d:\n", n);
  std::printf("  direct Unix datagram (baseline) %8.1f us\n", d);
  std::printf("  through softgrasp CanHub        %8.1f us   ratio %.1f x baseline\n", h, d > 0 ? h / d : 0.0);
  return 0;
}
