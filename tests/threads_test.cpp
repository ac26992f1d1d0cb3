// The default thread count: what the user asked for, else what the machine has free.
#include "sphlab/threads.hpp"

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>
#include <thread>

using namespace sphlab;

TEST_CASE("an explicit thread count and OMP_NUM_THREADS win over the load") {
  CHECK(choose_thread_count(3).threads == 3);
  CHECK(choose_thread_count(3).reason == "--threads");
  const char* previous = std::getenv("OMP_NUM_THREADS");
  const std::string saved = previous ? previous : "";
  setenv("OMP_NUM_THREADS", "1", 1);
  CHECK(choose_thread_count(0).reason == "OMP_NUM_THREADS");
  if (previous == nullptr)
    unsetenv("OMP_NUM_THREADS");
  else
    setenv("OMP_NUM_THREADS", saved.c_str(), 1);
}

TEST_CASE("without a request the default leaves out the cores another process keeps busy") {
  std::atomic<bool> stop{false};
  std::thread busy([&] {
    volatile double sink = 0;
    while (!stop) sink = sink + 1.0;
  });
  const char* previous = std::getenv("OMP_NUM_THREADS");
  const std::string saved = previous ? previous : "";
  unsetenv("OMP_NUM_THREADS");
  const double measured = busy_cores(0.3);
  const ThreadChoice choice = choose_thread_count(0, 0.3);
  if (previous != nullptr) setenv("OMP_NUM_THREADS", saved.c_str(), 1);
  stop = true;
  busy.join();
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  INFO(choice.reason);
  CHECK(measured >= 0.7);  // the spinning thread alone keeps about one core busy
  CHECK(measured <= cores + 0.05);
  CHECK(choice.threads >= 1);
  CHECK(choice.threads <= std::max(1, cores - 1));
}

TEST_CASE("host_load: stolen time and busy cores between two readings of /proc/stat") {
  const double cores = static_cast<double>(std::thread::hardware_concurrency());
  const HostLoad load = host_load({1000, 600, 100, true}, {2000, 1100, 300, true});
  CHECK(load.valid);
  CHECK(load.steal_fraction == Approx(0.2));
  CHECK(load.busy_cores == Approx(0.5 * cores));  // stolen time counts as busy
  CHECK_FALSE(host_load({1000, 600, 100, true}, {1000, 600, 100, true}).valid);  // no time passed
  CHECK_FALSE(host_load({}, {2000, 1100, 300, true}).valid);                    // unreadable
  const HostCpuTimes now = host_cpu_times();
  REQUIRE(now.valid);  // Linux
  CHECK(now.idle <= now.total);
  CHECK(now.steal <= now.total);
}
