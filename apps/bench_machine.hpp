#pragma once
// The machine's own limits, measured for sphlab-bench's roofline (docs/benchmarks.md): peak
// double-precision arithmetic and memory bandwidth, on 1 and on all threads.

namespace sphlab::bench {

struct MachineLimits {
  double peak_flops_1_thread = 0;     ///< double-precision flop/s, one thread
  double peak_flops_all_threads = 0;  ///< the same on every hardware thread
  double bandwidth_1_thread = 0;      ///< bytes/s of a STREAM triad, one thread
  double bandwidth_all_threads = 0;   ///< the same on every hardware thread
};

/// Measures both: independent FMA chains on the widest vectors the build targets, and the
/// triad a = b + s c on arrays far larger than the caches; the best of several tries.
MachineLimits measure_machine_limits();

}  // namespace sphlab::bench
