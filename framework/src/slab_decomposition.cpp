#include "sphlab/slab_decomposition.hpp"

#include <algorithm>

#include "sphlab/diagnostics.hpp"

namespace sphlab {

SlabDecomposition::SlabDecomposition(const CellGrid& grid, const std::array<double, 3>& gravity,
                                     const Communicator& communicator, double rebalance_threshold)
    : grid_(grid), communicator_(communicator), rebalance_threshold_(rebalance_threshold) {
  double g2 = 0;
  for (double g : gravity) g2 += g * g;
  axis_ = -1;
  for (int d = 0; d < grid.dimension(); ++d) {
    const bool across_gravity = gravity[d] * gravity[d] < 0.5 * g2 || g2 == 0;
    if (across_gravity && (axis_ < 0 || grid.cells(d) > grid.cells(axis_))) axis_ = d;
  }
  if (axis_ < 0) axis_ = 0;  // gravity along a diagonal
  columns_ = grid.cells(axis_);
  band_ = grid.reach() + 1;
  const int ranks = communicator.size();
  if (columns_ < ranks * min_columns())
    throw InputError(
        "mpirun -np " + std::to_string(ranks),
        "the domain is " + std::to_string(columns_) + " search cells long, too short for " + std::to_string(ranks) +
            " slabs of at least " + std::to_string(min_columns()) + " cells",
        "run on at most " + std::to_string(std::max(1, columns_ / min_columns())) +
            " ranks, refine the resolution, or choose smaller cells (run.cell_size support/k: slabs at least "
            "(2k + 3)/k support radii wide, 5 at support, 3.5 at support/2, 3 at support/3)");
  cuts_.assign(static_cast<std::size_t>(ranks) + 1, 0);
  for (int r = 0; r <= ranks; ++r) cuts_[r] = static_cast<int>(static_cast<long>(columns_) * r / ranks);
  sent_.resize(ranks);
  received_first_.assign(ranks, 0);
  received_count_.assign(ranks, 0);
}

bool SlabDecomposition::fits(const std::vector<int>& cuts) const {
  if (cuts.size() != cuts_.size() || cuts.front() != 0 || cuts.back() != columns_) return false;
  for (std::size_t r = 1; r < cuts.size(); ++r)
    if (cuts[r] - cuts[r - 1] < min_columns()) return false;
  return true;
}

int SlabDecomposition::owner_of(int column) const {
  const auto it = std::upper_bound(cuts_.begin() + 1, cuts_.end() - 1, column);
  return static_cast<int>(it - (cuts_.begin() + 1));
}

std::vector<double> SlabDecomposition::column_histogram(const ParticleSet& p) const {
  std::vector<double> histogram(static_cast<std::size_t>(columns_), 0.0);
  const double* x = p.field(ParticleSet::position_names()[axis_]);
  const std::uint8_t* kind = p.kind();
  for (std::size_t i = 0; i < p.persistent_count(); ++i)
    histogram[column_of(x[i])] += kind[i] == static_cast<std::uint8_t>(Kind::fluid) ? 1.0 : wall_weight_;
  return histogram;
}

std::vector<int> SlabDecomposition::balanced_cuts(const std::vector<double>& histogram) const {
  const int ranks = communicator_.size(), width = min_columns();
  double total = 0;
  for (double h : histogram) total += h;
  std::vector<int> cuts(static_cast<std::size_t>(ranks) + 1, 0);
  cuts[ranks] = columns_;
  double cumulative = 0;
  int column = 0;
  for (int r = 1; r < ranks; ++r) {
    const double target = total * r / ranks;
    while (column < columns_ && cumulative + histogram[column] <= target) cumulative += histogram[column++];
    // Each slab at least `width` columns, leaving room for the slabs after it.
    const int cut = std::clamp(column, cuts[r - 1] + width, columns_ - (ranks - r) * width);
    for (; column < cut; ++column) cumulative += histogram[column];
    for (; column > cut; --column) cumulative -= histogram[column - 1];
    cuts[r] = cut;
  }
  return cuts;
}

double SlabDecomposition::imbalance(const std::vector<double>& histogram, const std::vector<int>& cuts) const {
  const int ranks = communicator_.size();
  double total = 0, largest = 0;
  for (int r = 0; r < ranks; ++r) {
    double load = 0;
    for (int c = cuts[r]; c < cuts[r + 1]; ++c) load += histogram[c];
    largest = std::max(largest, load);
    total += load;
  }
  return total > 0 ? largest * ranks / total : 1.0;
}

void SlabDecomposition::keep_own(ParticleSet& p) {
  // Every rank placed every particle: the histogram is already global.
  const std::vector<double> histogram = column_histogram(p);
  cuts_ = balanced_cuts(histogram);
  statistics_.imbalance = statistics_.largest_imbalance = imbalance(histogram, cuts_);
  std::vector<std::uint8_t> foreign(p.persistent_count(), 0);
  const double* x = p.field(ParticleSet::position_names()[axis_]);
  for (std::size_t i = 0; i < p.persistent_count(); ++i) foreign[i] = owner_of(column_of(x[i])) != communicator_.rank();
  p.remove_persistent(foreign);
}

void SlabDecomposition::redistribute(ParticleSet& p) {
  const int ranks = communicator_.size(), me = communicator_.rank();
  std::vector<double> histogram = column_histogram(p);
  communicator_.sum(histogram.data(), histogram.size());
  statistics_.imbalance = imbalance(histogram, cuts_);
  if (statistics_.imbalance > rebalance_threshold_) {
    const std::vector<int> cuts = balanced_cuts(histogram);
    const double balanced = imbalance(histogram, cuts);
    if (balanced < statistics_.imbalance) {
      cuts_ = cuts;
      statistics_.imbalance = balanced;
      ++statistics_.rebalances;
    }
  }
  statistics_.largest_imbalance = std::max(statistics_.largest_imbalance, statistics_.imbalance);

  const double* x = p.field(ParticleSet::position_names()[axis_]);
  by_owner_.resize(ranks);
  for (auto& list : by_owner_) list.clear();
  for (std::size_t i = 0; i < p.persistent_count(); ++i)
    by_owner_[owner_of(column_of(x[i]))].push_back(static_cast<std::uint32_t>(i));
  std::vector<std::vector<double>> outgoing(ranks);
  std::size_t sent = 0;
  for (int r = 0; r < ranks; ++r)
    if (r != me) {
      p.append_records(by_owner_[r], outgoing[r]);
      sent += by_owner_[r].size();
    }
  const std::vector<std::vector<double>> incoming = communicator_.exchange(outgoing);
  statistics_.migrated += sent;
  bool received = false;
  for (int r = 0; r < ranks; ++r) received |= r != me && !incoming[r].empty();
  if (sent == 0 && !received) return;  // most steps: nothing crossed a cut
  std::vector<double> kept;
  p.append_records(by_owner_[me], kept);  // this rank's own, in their order
  std::vector<const std::vector<double>*> records{&kept};
  for (int r = 0; r < ranks; ++r)
    if (r != me) records.push_back(&incoming[r]);
  p.assign_persistent_records(records);
}

void SlabDecomposition::append_halos(ParticleSet& p) {
  const int ranks = communicator_.size(), me = communicator_.rank();
  fields_ = p.field_names();
  p.order_keys(keys_);
  const std::size_t held = p.total_count(), persistent = p.persistent_count();
  const double* x = p.field(ParticleSet::position_names()[axis_]);
  const std::uint8_t* role = p.kind();
  std::vector<const double*> data;
  for (const auto& name : fields_) data.push_back(p.field(name));
  // A local halo's body is its source's (mirror ghosts do not carry one).
  const auto body_field = std::find(fields_.begin(), fields_.end(), "body");
  const std::size_t body = body_field == fields_.end() ? fields_.size() : body_field - fields_.begin();
  std::vector<std::vector<double>> outgoing(ranks);
  for (int q = 0; q < ranks; ++q) {
    sent_[q].clear();
    if (q != me - 1 && q != me + 1) continue;
    const int lo = cuts_[q] - band_, hi = cuts_[q + 1] + band_;
    std::vector<double>& out = outgoing[q];
    for (std::size_t j = 0; j < held; ++j) {
      const int column = column_of(x[j]);
      if (column < lo || column >= hi) continue;
      sent_[q].push_back(static_cast<std::uint32_t>(j));
      out.push_back(role[j]);
      out.push_back(keys_[j]);
      const std::size_t source = j < persistent ? j : p.halo_source()[j - persistent];
      for (std::size_t f = 0; f < data.size(); ++f) out.push_back(data[f][f == body ? source : j]);
    }
    statistics_.halo_bytes += static_cast<double>(out.size() * sizeof(double));
  }
  const std::vector<std::vector<double>> incoming = communicator_.exchange(outgoing);
  const std::size_t stride = 2 + fields_.size();
  std::size_t total = 0;
  for (int r = 0; r < ranks; ++r) total += incoming[r].size() / stride;
  std::size_t next = p.append_remote_halos(total);
  std::vector<double*> target;
  for (const auto& name : fields_) target.push_back(p.field(name));
  std::uint8_t* target_role = p.kind();
  auto& keys = p.remote_order_keys();
  for (int r = 0; r < ranks; ++r) {
    received_first_[r] = next;
    received_count_[r] = incoming[r].size() / stride;
    for (std::size_t k = 0; k < incoming[r].size(); k += stride, ++next) {
      target_role[next] = static_cast<std::uint8_t>(incoming[r][k]);
      keys[next - persistent] = incoming[r][k + 1];
      for (std::size_t f = 0; f < target.size(); ++f) target[f][next] = incoming[r][k + 2 + f];
    }
  }
  statistics_.halo_particles = total;
  ++statistics_.halo_builds;
}

void SlabDecomposition::update_halo_fields(ParticleSet& p, const std::vector<std::string>& fields) {
  if (fields.empty()) return;
  const int ranks = communicator_.size();
  std::vector<const double*> data;
  for (const auto& name : fields) data.push_back(p.field(name));
  std::vector<std::vector<double>> outgoing(ranks);
  for (int q = 0; q < ranks; ++q) {
    for (const std::uint32_t j : sent_[q])
      for (const double* values : data) outgoing[q].push_back(values[j]);
    statistics_.halo_bytes += static_cast<double>(outgoing[q].size() * sizeof(double));
  }
  const std::vector<std::vector<double>> incoming = communicator_.exchange(outgoing);
  std::vector<double*> target;
  for (const auto& name : fields) target.push_back(p.field(name));
  for (int r = 0; r < ranks; ++r)
    for (std::size_t m = 0; m < received_count_[r]; ++m)
      for (std::size_t f = 0; f < target.size(); ++f)
        target[f][received_first_[r] + m] = incoming[r][m * fields.size() + f];
}

}  // namespace sphlab
