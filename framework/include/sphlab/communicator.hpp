#pragma once
// The processes of one run (issue 15): this process's rank among them, global reductions,
// and the few collective exchanges the domain decomposition needs. One process (no mpirun, or
// a build without MPI) is the base class, where every operation is the identity; under mpirun
// a build with MPI gets the MPI implementation (communicator.cpp). Nothing else in sphlab
// includes mpi.h.
#include <memory>
#include <string>
#include <vector>

#include "sphlab/reductions.hpp"

namespace sphlab {

class Communicator : public Reductions {
 public:
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  bool is_root() const { return rank() == 0; }
  bool distributed() const { return size() > 1; }
  /// Sends outgoing[r] to rank r (every rank) and returns what each rank sent here, by rank.
  virtual std::vector<std::vector<double>> exchange(const std::vector<std::vector<double>>& outgoing) const {
    return outgoing;
  }
  /// Each rank's `local` on rank 0, by rank; empty elsewhere.
  virtual std::vector<std::vector<double>> gather(const std::vector<double>& local) const { return {local}; }
  /// Ends every process of the run with `exit_code` (a rank that cannot go on).
  [[noreturn]] virtual void abort(int exit_code) const;
  /// Seconds spent communicating so far, and the collective calls made (for the run summary).
  double communication_seconds() const { return communication_seconds_; }
  std::size_t exchange_calls() const { return exchange_calls_; }
  std::size_t reduction_calls() const { return reduction_calls_; }

 protected:
  mutable double communication_seconds_ = 0;
  mutable std::size_t exchange_calls_ = 0, reduction_calls_ = 0;
};

/// The run's processes: MPI's world when this build has MPI and mpirun started the process
/// (call once, first thing in main), else one process. MPI is finalised at exit.
Communicator& open_world(int& argc, char**& argv);
/// The communicator open_world() chose (one process before it is called).
Communicator& world();
/// Whether this build can run on several ranks.
bool built_with_mpi();

}  // namespace sphlab
