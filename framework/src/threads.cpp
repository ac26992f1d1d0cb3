#include "sphlab/threads.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>
#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

namespace sphlab {
HostCpuTimes host_cpu_times() {
  HostCpuTimes times;
  std::ifstream stat("/proc/stat");
  std::string label;
  if (!(stat >> label) || label != "cpu") return times;
  double value = 0;
  // user nice system idle iowait irq softirq steal (guest time is already in user).
  for (int column = 0; column < 8 && stat >> value; ++column) {
    times.total += value;
    if (column == 3 || column == 4) times.idle += value;
    if (column == 7) times.steal += value;
  }
  times.valid = times.total > 0;
  return times;
}

HostLoad host_load(const HostCpuTimes& before, const HostCpuTimes& after) {
  const double total = after.total - before.total;
  if (!before.valid || !after.valid || !(total > 0)) return {};
  const double cores = static_cast<double>(std::thread::hardware_concurrency());
  return {(after.steal - before.steal) / total, cores * (1.0 - (after.idle - before.idle) / total), true};
}

double busy_cores(double sample_seconds) {
  const HostCpuTimes before = host_cpu_times();
  std::this_thread::sleep_for(std::chrono::duration<double>(sample_seconds));
  const HostLoad load = host_load(before, host_cpu_times());
  return load.valid ? load.busy_cores : -1;
}

double other_busy_cores(const HostLoad& load, double own_cpu_seconds, double wall_seconds) {
  if (!load.valid || !(wall_seconds > 0)) return -1;
  return std::max(0.0, load.busy_cores - own_cpu_seconds / wall_seconds);
}

int threads_for_load(int cores, double other_busy, int most) {
  return std::clamp(cores - static_cast<int>(std::lround(other_busy)), 1, std::max(most, 1));
}

namespace {

double wall_seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

LoadFollower::LoadFollower(int most, double interval_seconds)
    : most_(std::max(most, 1)),
      current_(std::clamp(omp_get_max_threads(), 1, most_)),
      cores_(std::max(1, omp_get_num_procs())),  // those this process may run on
      interval_(interval_seconds),
      last_wall_(wall_seconds_now()),
      last_cpu_(process_cpu_seconds()),
      last_host_(host_cpu_times()) {}

std::optional<LoadFollower::Change> LoadFollower::poll() {
  const double wall = wall_seconds_now();
  if (wall - last_wall_ < interval_) return std::nullopt;
  const double cpu = process_cpu_seconds();
  const HostCpuTimes host = host_cpu_times();
  const double other_busy = other_busy_cores(host_load(last_host_, host), cpu - last_cpu_, wall - last_wall_);
  last_wall_ = wall;
  last_cpu_ = cpu;
  last_host_ = host;
  if (other_busy < 0) return std::nullopt;
  return observe(other_busy);
}

std::optional<LoadFollower::Change> LoadFollower::observe(double other_busy) {
  const int wanted = threads_for_load(cores_, other_busy, most_);
  const bool again = wanted == asked_;  // two readings in a row: not a passing burst
  asked_ = wanted;
  if (wanted == current_ || !again) return std::nullopt;
  const Change change{current_, wanted, other_busy};
  current_ = wanted;
  omp_set_num_threads(current_);
  return change;
}

namespace {

#if defined(__x86_64__) || defined(__i386__)
constexpr unsigned kFlushToZero = 0x8000, kDenormalsAreZero = 0x0040;  // MXCSR bits 15 and 6
void set_thread_flush(bool flush) {
  const unsigned bits = kFlushToZero | kDenormalsAreZero;
  _mm_setcsr(flush ? (_mm_getcsr() | bits) : (_mm_getcsr() & ~bits));
}
bool thread_flush() { return (_mm_getcsr() & (kFlushToZero | kDenormalsAreZero)) != 0; }
constexpr bool kHasFlushMode = true;
#elif defined(__aarch64__)
constexpr std::uint64_t kFlushToZero = std::uint64_t{1} << 24;  // FPCR.FZ
std::uint64_t read_fpcr() {
  std::uint64_t fpcr = 0;
  __asm__ volatile("mrs %0, fpcr" : "=r"(fpcr));
  return fpcr;
}
void set_thread_flush(bool flush) {
  const std::uint64_t fpcr = flush ? (read_fpcr() | kFlushToZero) : (read_fpcr() & ~kFlushToZero);
  __asm__ volatile("msr fpcr, %0" : : "r"(fpcr));
}
bool thread_flush() { return (read_fpcr() & kFlushToZero) != 0; }
constexpr bool kHasFlushMode = true;
#else
void set_thread_flush(bool) {}
bool thread_flush() { return false; }
constexpr bool kHasFlushMode = false;
#endif

}  // namespace

bool set_flush_subnormals(bool flush) {
  if (!kHasFlushMode) return false;
  set_thread_flush(flush);
  // Every thread of the pool, as many as a team may have; threads made later (a team that
  // grows, LoadFollower) inherit the mode from the thread that starts them.
  const int pool = std::max(omp_get_max_threads(), omp_get_num_procs());
#pragma omp parallel num_threads(pool)
  set_thread_flush(flush);
  return true;
}

bool flush_subnormals_enabled() { return thread_flush(); }

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

bool openmp_runtime_is_libgomp() {
  // LLVM's and Intel's runtimes also export libgomp's entry points, but libgomp no kmp_ ones.
  return dlsym(RTLD_DEFAULT, "GOMP_parallel") != nullptr && dlsym(RTLD_DEFAULT, "kmp_set_blocktime") == nullptr;
}

void bound_openmp_spin_wait(char** argv) {
  if (!openmp_runtime_is_libgomp()) return;
  if (std::getenv("GOMP_SPINCOUNT") != nullptr || std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  if (setenv("GOMP_SPINCOUNT", std::to_string(kOpenMPSpinCount).c_str(), 0) != 0) return;
  execv("/proc/self/exe", argv);  // returns only if it failed: the runtime's default stays
  unsetenv("GOMP_SPINCOUNT");     // so that the log does not claim a spin count the runtime never read
}

std::string openmp_wait_description() {
  if (const char* policy = std::getenv("OMP_WAIT_POLICY")) return fmt::format("waits as OMP_WAIT_POLICY = {}", policy);
  if (!openmp_runtime_is_libgomp()) {
    if (const char* blocktime = std::getenv("KMP_BLOCKTIME"))
      return fmt::format("waits as KMP_BLOCKTIME = {}", blocktime);
    return "waits as the OpenMP runtime's default (not libgomp)";
  }
  if (const char* spin = std::getenv("GOMP_SPINCOUNT"))
    return fmt::format("waits spin GOMP_SPINCOUNT = {} times, then sleep", spin);
  return "waits as the OpenMP runtime's default";
}

ThreadChoice choose_thread_count(int requested, double sample_seconds) {
  if (requested > 0) return {requested, "--threads"};
  if (const char* env = std::getenv("OMP_NUM_THREADS"); env != nullptr && std::atoi(env) > 0)
    return {omp_get_max_threads(), "OMP_NUM_THREADS"};
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const double busy = busy_cores(sample_seconds);
  if (busy < 0) return {cores, fmt::format("all {} cores (load unknown)", cores), true};
  const int free_cores = threads_for_load(cores, busy, cores);
  return {free_cores, fmt::format("{} of {} cores idle (other processes keep {:.1f} busy)", free_cores, cores, busy),
          true};
}

ThreadChoice limit_to_particles(const ThreadChoice& choice, std::size_t particles) {
  const std::size_t useful = std::max<std::size_t>(particles / kParticlesPerThread, 1);
  if (!choice.chosen || useful >= static_cast<std::size_t>(choice.threads)) return choice;
  return {
      static_cast<int>(useful),
      fmt::format("{}; {} particles keep {} busy (one per {})", choice.reason, particles, useful, kParticlesPerThread),
      true};
}

}  // namespace sphlab
