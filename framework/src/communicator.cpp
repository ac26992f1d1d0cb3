// One process, or MPI's world (built with SPHLAB_MPI, started by mpirun).
#include "sphlab/communicator.hpp"

#include <chrono>
#include <cstdlib>

#ifdef SPHLAB_MPI
#include <mpi.h>
#endif

namespace sphlab {

void Communicator::abort(int exit_code) const { std::exit(exit_code); }

namespace {

Communicator g_single;
Communicator* g_world = &g_single;

#ifdef SPHLAB_MPI
/// Whether an MPI launcher started this process (OpenMPI, MPICH/Hydra, Slurm's PMI).
bool launched_by_mpirun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator(int& argc, char**& argv) {
    MPI_Init(&argc, &argv);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    std::atexit([] {
      int finalized = 0;
      MPI_Finalized(&finalized);
      if (!finalized) MPI_Finalize();
    });
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* values, std::size_t n) const override {
    const Timer timer(*this);
    ++reduction_calls_;
    MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(n), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  }
  void max(double* values, std::size_t n) const override {
    const Timer timer(*this);
    ++reduction_calls_;
    MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(n), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  }
  std::vector<std::vector<double>> exchange(const std::vector<std::vector<double>>& outgoing) const override {
    const Timer timer(*this);
    ++exchange_calls_;
    std::vector<int> send_counts(size_), receive_counts(size_), send_offsets(size_), receive_offsets(size_);
    std::vector<double> send;
    for (int r = 0; r < size_; ++r) {
      send_counts[r] = static_cast<int>(outgoing[r].size());
      send_offsets[r] = static_cast<int>(send.size());
      send.insert(send.end(), outgoing[r].begin(), outgoing[r].end());
    }
    MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < size_; ++r) {
      receive_offsets[r] = total;
      total += receive_counts[r];
    }
    std::vector<double> received(static_cast<std::size_t>(total));
    MPI_Alltoallv(send.data(), send_counts.data(), send_offsets.data(), MPI_DOUBLE, received.data(),
                  receive_counts.data(), receive_offsets.data(), MPI_DOUBLE, MPI_COMM_WORLD);
    std::vector<std::vector<double>> incoming(size_);
    for (int r = 0; r < size_; ++r)
      incoming[r].assign(received.begin() + receive_offsets[r],
                         received.begin() + receive_offsets[r] + receive_counts[r]);
    return incoming;
  }
  std::vector<std::vector<double>> gather(const std::vector<double>& local) const override {
    const Timer timer(*this);
    int count = static_cast<int>(local.size());
    std::vector<int> counts(size_), offsets(size_);
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[r] = total;
      total += counts[r];
    }
    std::vector<double> all(rank_ == 0 ? static_cast<std::size_t>(total) : 0);
    MPI_Gatherv(local.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0,
                MPI_COMM_WORLD);
    if (rank_ != 0) return {};
    std::vector<std::vector<double>> by_rank(size_);
    for (int r = 0; r < size_; ++r) by_rank[r].assign(all.begin() + offsets[r], all.begin() + offsets[r] + counts[r]);
    return by_rank;
  }
  [[noreturn]] void abort(int exit_code) const override {
    MPI_Abort(MPI_COMM_WORLD, exit_code);
    std::exit(exit_code);
  }

 private:
  /// Adds the scope's wall time to communication_seconds_.
  struct Timer {
    explicit Timer(const MpiCommunicator& owner) : owner_(owner), start_(std::chrono::steady_clock::now()) {}
    ~Timer() {
      owner_.communication_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }
    const MpiCommunicator& owner_;
    std::chrono::steady_clock::time_point start_;
  };
  int rank_ = 0, size_ = 1;
};
#endif

}  // namespace

Communicator& open_world(int& argc, char**& argv) {
#ifdef SPHLAB_MPI
  static std::unique_ptr<Communicator> mpi;
  if (!mpi && launched_by_mpirun()) {
    mpi = std::make_unique<MpiCommunicator>(argc, argv);
    g_world = mpi.get();
  }
#else
  (void)argc, (void)argv;
#endif
  return *g_world;
}

Communicator& world() { return *g_world; }

bool built_with_mpi() {
#ifdef SPHLAB_MPI
  return true;
#else
  return false;
#endif
}

}  // namespace sphlab
