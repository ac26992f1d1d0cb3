#include "sphlab/threads.hpp"

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

namespace sphlab {
namespace {

/// Total and idle jiffies of all cores (the first line of /proc/stat); false if unreadable.
bool read_cpu_times(double& total, double& idle) {
  std::ifstream stat("/proc/stat");
  std::string label;
  if (!(stat >> label) || label != "cpu") return false;
  total = idle = 0;
  double value = 0;
  for (int column = 0; column < 8 && stat >> value; ++column) {
    total += value;
    if (column == 3 || column == 4) idle += value;  // idle, iowait
  }
  return total > 0;
}

}  // namespace

double busy_cores(double sample_seconds) {
  double total0 = 0, idle0 = 0, total1 = 0, idle1 = 0;
  if (!read_cpu_times(total0, idle0)) return -1;
  std::this_thread::sleep_for(std::chrono::duration<double>(sample_seconds));
  if (!read_cpu_times(total1, idle1) || total1 <= total0) return -1;
  const double cores = static_cast<double>(std::thread::hardware_concurrency());
  return cores * (1.0 - (idle1 - idle0) / (total1 - total0));
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

ThreadChoice choose_thread_count(int requested, double sample_seconds) {
  if (requested > 0) return {requested, "--threads"};
  if (const char* env = std::getenv("OMP_NUM_THREADS"); env != nullptr && std::atoi(env) > 0)
    return {omp_get_max_threads(), "OMP_NUM_THREADS"};
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const double busy = busy_cores(sample_seconds);
  if (busy < 0) return {cores, fmt::format("all {} cores (load unknown)", cores)};
  const int free_cores = std::clamp(cores - static_cast<int>(std::lround(busy)), 1, cores);
  return {free_cores, fmt::format("{} of {} cores idle (other processes keep {:.1f} busy)", free_cores, cores, busy)};
}

}  // namespace sphlab
