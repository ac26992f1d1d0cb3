// The default thread count (what the user asked for, else what the machine has free), the
// machine load it reads, and the floating-point mode of the threads.
#include "sphlab/threads.hpp"

#include <omp.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <thread>

#include "helpers.hpp"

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
  CHECK(choice.chosen);
}

TEST_CASE("a chosen thread count is limited to one per kParticlesPerThread particles, an asked one is not") {
  const ThreadChoice idle{4, "4 of 4 cores idle", true};
  CHECK(limit_to_particles(idle, kParticlesPerThread - 1).threads == 1);
  CHECK(limit_to_particles(idle, 0).threads == 1);
  CHECK(limit_to_particles(idle, 2 * kParticlesPerThread).threads == 2);
  CHECK(limit_to_particles(idle, 3 * kParticlesPerThread + 1).threads == 3);
  CHECK(limit_to_particles(idle, 10 * kParticlesPerThread).threads == 4);  // never above the idle cores
  CHECK(limit_to_particles(idle, 10 * kParticlesPerThread).reason == idle.reason);
  const ThreadChoice limited = limit_to_particles(idle, 2 * kParticlesPerThread);
  CHECK(limited.reason.find("particles keep 2 busy") != std::string::npos);
  CHECK(limited.chosen);
  CHECK(limit_to_particles(choose_thread_count(3), 10).threads == 3);  // --threads
  CHECK_FALSE(choose_thread_count(3).chosen);
}

TEST_CASE("threads_for_load: the cores other processes leave idle, between 1 and the most") {
  CHECK(threads_for_load(2, 0.0, 2) == 2);
  CHECK(threads_for_load(2, 0.4, 2) == 2);
  CHECK(threads_for_load(2, 0.6, 2) == 1);
  CHECK(threads_for_load(2, 2.0, 2) == 1);  // never below one
  CHECK(threads_for_load(8, 3.0, 4) == 4);  // never above the most
  CHECK(threads_for_load(8, 3.0, 8) == 5);
  CHECK(threads_for_load(4, 0.0, 0) == 1);
}

TEST_CASE("other_busy_cores: the machine's busy cores less this process's share of the reading") {
  const HostLoad two_busy{0.0, 2.0, true};
  CHECK(other_busy_cores(two_busy, 1.5, 1.0) == Approx(0.5));  // 1.5 CPU seconds in 1 s: 1.5 cores its own
  CHECK(other_busy_cores(two_busy, 1.0, 2.0) == Approx(1.5));
  CHECK(other_busy_cores(two_busy, 3.0, 1.0) == 0.0);  // never below 0 (the readings' rounding)
  CHECK(other_busy_cores(HostLoad{}, 1.0, 1.0) < 0);   // unknown load
  CHECK(other_busy_cores(two_busy, 1.0, 0.0) < 0);     // no time between the readings
}

TEST_CASE("LoadFollower: the team follows the load after two readings in a row that ask for another count") {
  const int cores = omp_get_num_procs();
  if (cores < 2) {
    WARN("one core: the team is one thread whatever the load; not tested");
    return;
  }
  const test::ScopedThreads team(2);
  LoadFollower follower(2);
  CHECK(follower.threads() == 2);
  const double all_but_one = cores - 1.0;      // other processes leave one core idle
  CHECK_FALSE(follower.observe(all_but_one));  // one reading: perhaps a passing burst
  const auto shrunk = follower.observe(all_but_one);
  REQUIRE(shrunk);
  CHECK(shrunk->from == 2);
  CHECK(shrunk->to == 1);
  CHECK(shrunk->other_busy == all_but_one);
  CHECK(follower.threads() == 1);
  CHECK(omp_get_max_threads() == 1);
  CHECK_FALSE(follower.observe(all_but_one));  // no change
  CHECK_FALSE(follower.observe(0.0));          // idle again, once
  CHECK_FALSE(follower.observe(all_but_one));  // and busy: no change, and the count restarts
  CHECK_FALSE(follower.observe(0.0));
  const auto grown = follower.observe(0.0);
  REQUIRE(grown);
  CHECK(grown->to == 2);  // at most the most, on any number of idle cores
  CHECK(omp_get_max_threads() == 2);
}

TEST_CASE("host_load: stolen time and busy cores between two readings of /proc/stat") {
  const double cores = static_cast<double>(std::thread::hardware_concurrency());
  const HostLoad load = host_load({1000, 600, 100, true}, {2000, 1100, 300, true});
  CHECK(load.valid);
  CHECK(load.steal_fraction == Approx(0.2));
  CHECK(load.busy_cores == Approx(0.5 * cores));                                 // stolen time counts as busy
  CHECK_FALSE(host_load({1000, 600, 100, true}, {1000, 600, 100, true}).valid);  // no time passed
  CHECK_FALSE(host_load({}, {2000, 1100, 300, true}).valid);                     // unreadable
  const HostCpuTimes now = host_cpu_times();
  REQUIRE(now.valid);  // Linux
  CHECK(now.idle <= now.total);
  CHECK(now.steal <= now.total);
}

namespace {
/// Whether the calling thread flushes: a subnormal result becomes zero (FTZ) and a
/// subnormal operand counts as zero (DAZ).
bool thread_flushes() {
  volatile double smallest_normal = std::numeric_limits<double>::min();
  volatile double half = 0.5;
  const double result = smallest_normal * half;  // subnormal, or 0 when flushed
  const std::uint64_t one_bit = 1;
  double denorm_min = 0;
  std::memcpy(&denorm_min, &one_bit, sizeof denorm_min);
  volatile double operand = denorm_min, one = 1.0;
  const double passed = operand * one;  // denorm_min, or 0 when treated as zero
  return result == 0.0 && passed == 0.0;
}
}  // namespace

TEST_CASE("set_flush_subnormals sets the mode on the calling thread and on every OpenMP thread") {
  const bool before = flush_subnormals_enabled();
  for (const bool flush : {true, false}) {
    if (!set_flush_subnormals(flush)) {
      WARN("this CPU has no flush-to-zero mode");
      return;
    }
    CHECK(flush_subnormals_enabled() == flush);
    CHECK(thread_flushes() == flush);
    std::atomic<int> agreeing{0}, team{0};
#pragma omp parallel num_threads(2)
    {
      ++team;
      if (thread_flushes() == flush) ++agreeing;
    }
    CHECK(agreeing == team.load());
  }
  set_flush_subnormals(before);
}

TEST_CASE("run.flush_subnormals: on by default, in the resolved scene, and set on the threads by a simulation") {
  const bool before = flush_subnormals_enabled();
  json raw = test::small_scene();
  CHECK(resolve_scene(raw).resolved["run"]["flush_subnormals"] == true);
  CHECK(resolve_scene(raw).flush_subnormals);
  if (!set_flush_subnormals(true)) {
    WARN("this CPU has no flush-to-zero mode");
    return;
  }
  raw["run"]["flush_subnormals"] = false;
  CHECK_FALSE(test::make_simulation(raw)->scene().flush_subnormals);
  CHECK_FALSE(flush_subnormals_enabled());
  raw["run"]["flush_subnormals"] = true;
  test::make_simulation(raw);
  CHECK(flush_subnormals_enabled());
  raw["run"]["flush_subnormals"] = "yes";
  CHECK_THROWS_WITH(resolve_scene(raw), Catch::Contains("/run/flush_subnormals"));
  set_flush_subnormals(before);
}

namespace {
/// The spin count the OpenMP runtime of `sphlab --version` reports last (OMP_DISPLAY_ENV):
/// the one of the process that ran, after bound_openmp_spin_wait started it again.
std::string runtime_spin_count(const std::string& environment) {
  const test::CommandResult r = test::run_command("env -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY " + environment +
                                                  " OMP_DISPLAY_ENV=verbose " + SPHLAB_BINARY + " --version");
  REQUIRE(r.exit_code == 0);
  const std::string key = "GOMP_SPINCOUNT = '";
  const std::size_t at = r.output.rfind(key);
  REQUIRE(at != std::string::npos);
  const std::size_t value = at + key.size();
  return r.output.substr(value, r.output.find('\'', value) - value);
}
}  // namespace

TEST_CASE("sphlab bounds libgomp's spin wait unless the environment chooses one") {
#if defined(__GNUC__) && !defined(__clang__)
  CHECK(openmp_runtime_is_libgomp());  // GCC's -fopenmp links libgomp
#endif
  if (openmp_runtime_is_libgomp()) {
    CHECK(runtime_spin_count("") == std::to_string(kOpenMPSpinCount));
    CHECK(runtime_spin_count("GOMP_SPINCOUNT=77") == "77");
    // The user's wait policy is the runtime's to interpret: sphlab sets no spin count beside it.
    CHECK(runtime_spin_count("OMP_WAIT_POLICY=active") != std::to_string(kOpenMPSpinCount));
  }
  // The run's log says how its threads wait (another runtime, such as Clang's libomp, keeps its own).
  json scene = test::small_scene();
  scene["run"]["t_end"] = 0.02;
  const std::filesystem::path path = test::write_scene("spin_wait", scene), out = test::fresh_folder("spin_wait");
  const test::CommandResult run =
      test::run_command("env -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY " + std::string(SPHLAB_BINARY) + " run " +
                        path.string() + " --out " + out.string() + " --threads 1");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string expected =
      openmp_runtime_is_libgomp()
          ? "waits spin GOMP_SPINCOUNT = " + std::to_string(kOpenMPSpinCount) + " times, then sleep"
          : "waits as the OpenMP runtime's default (not libgomp)";
  CHECK(run.output.find(expected) != std::string::npos);
}
