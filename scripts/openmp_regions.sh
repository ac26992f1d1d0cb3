#!/usr/bin/env bash
# Where a run's OpenMP time goes between and in parallel regions: runs COMMAND with a
# preloaded shim of libgomp's GOMP_parallel and GOMP_barrier (built here from the C below)
# and prints, per parallel region (by its outlined function), how often it ran and its mean
# wall time on the calling thread; per caller of GOMP_parallel, the serial gap since the end
# of the region before (the time the other threads wait for, or sleep through); and the
# barriers thread 0 passed inside regions, over every process the command starts. GCC builds
# only (libgomp); times are wall clock. Regions started through other entry points (combined
# parallel loops with dynamic schedules, parallel sections) are not timed: their time counts in
# the gap before the next region. The command's output goes to stderr, its exit code is kept.
# Usage: bash scripts/openmp_regions.sh COMMAND [ARGS...]
#   e.g. bash scripts/openmp_regions.sh build/sphlab-bench case --particles 10000 --threads 2 --reps 1
set -euo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" || $# -eq 0 ]]; then sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0"; exit 0; fi
for tool in cc addr2line; do
  command -v "$tool" > /dev/null || { echo "openmp_regions: needs $tool (apt-get install gcc binutils)" >&2; exit 2; }
done
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cat > "$work/shim.c" <<'C'
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>
#include <omp.h>
enum { kKeys = 512 };
struct entry { void* key; double seconds; long count; };
static struct entry regions[kKeys], gaps[kKeys];
static long barriers;
static double last_end = -1;
static void (*real_parallel)(void (*)(void*), void*, unsigned, unsigned);
static void (*real_barrier)(void);
static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}
static void add(struct entry* table, void* key, double seconds) {
  for (int i = 0; i < kKeys; ++i)
    if (table[i].key == key || table[i].key == NULL) {
      table[i].key = key;
      table[i].seconds += seconds;
      ++table[i].count;
      return;
    }
}
void GOMP_parallel(void (*fn)(void*), void* data, unsigned threads, unsigned flags) {
  if (!real_parallel) real_parallel = (void (*)(void (*)(void*), void*, unsigned, unsigned))dlsym(RTLD_NEXT, "GOMP_parallel");
  const double start = now();
  if (last_end >= 0) add(gaps, __builtin_return_address(0), start - last_end);
  real_parallel(fn, data, threads, flags);
  last_end = now();
  add(regions, (void*)fn, last_end - start);
}
void GOMP_barrier(void) {
  if (!real_barrier) real_barrier = (void (*)(void))dlsym(RTLD_NEXT, "GOMP_barrier");
  if (omp_get_thread_num() == 0) __atomic_add_fetch(&barriers, 1, __ATOMIC_RELAXED);
  real_barrier();
}
static void dump(FILE* out, const char* kind, const struct entry* table) {
  for (int i = 0; i < kKeys && table[i].key; ++i) {
    Dl_info info;
    if (!dladdr(table[i].key, &info) || !info.dli_fname) continue;
    fprintf(out, "%s %s 0x%lx %ld %.9f\n", kind, info.dli_fname,
            (unsigned long)((const char*)table[i].key - (const char*)info.dli_fbase), table[i].count, table[i].seconds);
  }
}
__attribute__((destructor)) static void report(void) {
  const char* folder = getenv("SPHLAB_OPENMP_REGIONS_DIR");
  if (!folder) return;
  char path[4096];
  snprintf(path, sizeof path, "%s/%ld.txt", folder, (long)getpid());  /* one file per process */
  FILE* out = fopen(path, "w");
  if (!out) return;
  dump(out, "region", regions);
  dump(out, "gap", gaps);
  fprintf(out, "barriers - - %ld 0\n", barriers);
  fclose(out);
}
C
cc -O2 -shared -fPIC -fopenmp "$work/shim.c" -o "$work/shim.so" -ldl
# The programs execute themselves again to bound libgomp's spin (docs/benchmarks.md): set it
# here, so that the process measured is the one started.
mkdir "$work/raw"
status=0
GOMP_SPINCOUNT="${GOMP_SPINCOUNT:-300}" SPHLAB_OPENMP_REGIONS_DIR="$work/raw" LD_PRELOAD="$work/shim.so" "$@" >&2 || status=$?
/usr/bin/python3 - "$work/raw" <<'PY' || status=1
import collections, glob, subprocess, sys
files = glob.glob(sys.argv[1] + "/*.txt")
if not files:
    sys.exit("openmp_regions: no process reported (not a libgomp build, or killed before exit)")
totals = collections.defaultdict(lambda: [0, 0.0])
for path in files:
    for line in open(path):
        kind, dso, offset, count, seconds = line.split()
        totals[(kind, dso, offset)][0] += int(count)
        totals[(kind, dso, offset)][1] += float(seconds)
rows = [(kind, dso, offset, count, seconds) for (kind, dso, offset), (count, seconds) in totals.items()]
def name(dso, offset):
    text = subprocess.run(["addr2line", "-f", "-C", "-e", dso, offset], capture_output=True, text=True).stdout
    symbol = (text.splitlines() or ["?"])[0].replace("(anonymous namespace)", "{anon}")
    return symbol.split("(")[0][:100]  # without the argument list
for kind, title in (("region", "parallel regions (by outlined function)"), ("gap", "serial gaps before a region (by caller)")):
    print(f"{title}: count, total ms, mean us")
    for _, dso, offset, count, seconds in sorted((r for r in rows if r[0] == kind), key=lambda r: -r[4]):
        print(f"  {count:8d} {1e3 * seconds:10.3f} {1e6 * seconds / count:9.1f}  {name(dso, offset)}")
print(f"barriers inside regions (thread 0): {sum(r[3] for r in rows if r[0] == 'barriers')}")
print(f"processes: {len(files)}")
PY
exit "$status"
