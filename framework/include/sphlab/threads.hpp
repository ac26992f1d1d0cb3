#pragma once
// The OpenMP thread count of a run, the machine load it is chosen from, the CPU time its threads use, and
// their floating-point mode for subnormals. Results do not depend on the thread count (the sums are ordered),
// only the speed does: on a shared machine more threads than free cores make every barrier wait for a
// descheduled thread, and a run slows down several times.
#include <cstddef>
#include <optional>
#include <string>

namespace sphlab {

struct ThreadChoice {
  int threads = 1;
  std::string reason;   ///< why this count, for the log
  bool chosen = false;  ///< from the machine's load, not asked for (--threads, OMP_NUM_THREADS)
};

/// Particles per thread below which a default thread count stops growing: a step's parallel
/// regions and barriers cost the same at any size. On the benchmark's host, 2 threads against
/// 1 (alternated runs): 0.58x at 1000 particles, 0.78x at 2000, 1.03x at 3000, 1.15x at 4000
/// (docs/benchmarks.md, "Threads for small scenes").
inline constexpr std::size_t kParticlesPerThread = 1500;

/// `requested` if positive (--threads), else OMP_NUM_THREADS if set, else the cores that
/// other processes leave idle (sampled from /proc/stat over `sample_seconds`), at least 1.
ThreadChoice choose_thread_count(int requested, double sample_seconds = 0.2);

/// A chosen count (not one asked for) lowered to one thread per kParticlesPerThread of
/// `particles` (the fluid particles a process computes), at least 1; the reason says so.
ThreadChoice limit_to_particles(const ThreadChoice& choice, std::size_t particles);

/// The machine's cumulative CPU time from /proc/stat (all cores, in its clock ticks).
struct HostCpuTimes {
  double total = 0;
  double idle = 0;   ///< idle and waiting for I/O
  double steal = 0;  ///< taken by the hypervisor for other guests (a virtual machine's noise)
  bool valid = false;
};
HostCpuTimes host_cpu_times();

/// The machine's load between two readings.
struct HostLoad {
  double steal_fraction = 0;  ///< of all cores' time
  double busy_cores = 0;      ///< cores not idle (stolen time counts as busy)
  bool valid = false;
};
HostLoad host_load(const HostCpuTimes& before, const HostCpuTimes& after);

/// Cores kept busy by all processes over `sample_seconds` (from /proc/stat); negative if unknown.
double busy_cores(double sample_seconds);

/// Cores the other processes kept busy over a reading of `load` that took `wall_seconds`, in
/// which this process used `own_cpu_seconds` (at least 0; negative where the load is unknown).
double other_busy_cores(const HostLoad& load, double own_cpu_seconds, double wall_seconds);

/// The team for `cores` cores of which other processes keep `other_busy` busy: the idle ones
/// (rounded, as choose_thread_count), between 1 and `most`.
int threads_for_load(int cores, double other_busy, int most);

/// Follows the machine's load during a run whose thread count was chosen (ThreadChoice::chosen,
/// one process): every `interval_seconds` it reads /proc/stat and this process's CPU time, and
/// where two readings in a row leave another number of cores idle for this process than its
/// team has threads, sets the team to that (threads_for_load, at most `most`: the count
/// limit_to_particles allows on all cores). The team begins as omp_get_max_threads(). So a run
/// that another job starts to share gives up the core the job takes, instead of making each
/// barrier wait for a descheduled thread, and takes it back when the job ends. Results do not
/// depend on the thread count (the sums are ordered).
class LoadFollower {
 public:
  struct Change {
    int from = 0, to = 0;
    double other_busy = 0;  ///< cores the other processes kept busy over the last reading
  };
  explicit LoadFollower(int most, double interval_seconds = 1.0);
  /// Between steps: reads the load where the interval has passed; the team's change, if any
  /// (omp_set_num_threads called).
  std::optional<Change> poll();
  /// One reading of the other processes' busy cores: the change it makes, if any (the rule of
  /// poll, without the clock and /proc/stat).
  std::optional<Change> observe(double other_busy);
  int threads() const { return current_; }

 private:
  int most_, current_, cores_;
  int asked_ = 0;  ///< what the last reading asked for
  double interval_;
  double last_wall_ = 0, last_cpu_ = 0;
  HostCpuTimes last_host_;
};

/// Whether floating-point results and operands below the smallest normal number (subnormals,
/// |x| < 2.2e-308 in double) are flushed to zero: x86 MXCSR's FTZ and DAZ bits, AArch64
/// FPCR's FZ. Sets it on the calling thread and on every thread of the OpenMP pool (threads
/// created later inherit it from the thread that starts them). Flows starting from rest keep
/// velocity differences that shrink, step by step, into subnormals, each of which costs a
/// microcode assist of the CPU. Returns false where the CPU has no such mode (nothing changed).
bool set_flush_subnormals(bool flush);
/// The mode of the calling thread (false where the CPU has none).
bool flush_subnormals_enabled();

/// The spin count of OpenMP's waits in sphlab's programs: a thread that waits at a barrier
/// spins this many times (a pause instruction each, about 18 ns on the benchmark's host: 5
/// us), then sleeps, instead of libgomp's default 300000 (5 ms, longer than a scheduler time
/// slice). When another process shares a core with one of the team, the waiting thread then
/// frees its core, and the scheduler moves the descheduled thread onto it instead of letting
/// the waiter spin for a whole time slice (docs/benchmarks.md, "Waiting threads").
inline constexpr int kOpenMPSpinCount = 300;

/// Whether this process's OpenMP runtime is GCC's libgomp, whose spin GOMP_SPINCOUNT sets
/// (GCC builds; Clang's builds use LLVM's libomp, which has its own KMP_BLOCKTIME).
bool openmp_runtime_is_libgomp();

/// With libgomp, sets GOMP_SPINCOUNT to kOpenMPSpinCount unless the environment sets
/// GOMP_SPINCOUNT or OMP_WAIT_POLICY (the user's choice wins), and then executes the program
/// again with the same arguments: libgomp reads its environment when it is loaded, before
/// main. A program calls it first thing in main; where the program cannot be executed again
/// (no /proc/self/exe), it returns and the runtime's default stays. Other runtimes keep
/// their defaults.
void bound_openmp_spin_wait(char** argv);

/// How OpenMP's threads wait in this process, for the log: the spin count or the wait policy
/// of the environment.
std::string openmp_wait_description();

/// CPU time of this process, all threads: what a run costs on a shared machine, where the wall
/// time also counts the other jobs.
double process_cpu_seconds();

}  // namespace sphlab
