#pragma once
// What the integrators advance, declared by the particle kinds before the run (StateLayout)
// and handed to the integrator as views of (field, particle range) pairs (IntegratedState).
// The fluid moves (x' = v + correction, v' = a) and integrates its density; dynamic wall
// particles integrate only their density. An integrator loops over what it is given and never
// names a field, so a new integrated field needs no integrator edit.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "sphlab/particles.hpp"

namespace sphlab {

/// Which fields each persistent kind integrates.
struct StateLayout {
  /// A first-order variable: value' = rate. `proportional` marks a rate proportional to the
  /// value (the density: d rho/dt = rho * div-like sum), which schemes may integrate in a
  /// form exact for that case (the symplectic scheme's rho update).
  struct Scalar {
    std::string value, rate;
    bool proportional = false;
  };
  struct KindState {
    bool moves = false;  ///< positions and velocities integrated
    std::vector<Scalar> scalars;
  };
  std::array<KindState, kPersistentKinds> kinds{};

  const KindState& of(Kind kind) const { return kinds[static_cast<int>(kind)]; }
  KindState& of(Kind kind) { return kinds[static_cast<int>(kind)]; }
  bool integrates(Kind kind, const std::string& field) const {
    for (const auto& s : of(kind).scalars)
      if (s.value == field) return true;
    return false;
  }
  /// Every scalar field some kind integrates, each once (for integrators' own fields).
  std::vector<std::string> scalar_fields() const {
    std::vector<std::string> names;
    for (const auto& k : kinds)
      for (const auto& s : k.scalars) {
        bool seen = false;
        for (const auto& n : names) seen |= n == s.value;
        if (!seen) names.push_back(s.value);
      }
    return names;
  }
  bool anything_moves() const {
    for (const auto& k : kinds)
      if (k.moves) return true;
    return false;
  }
};

/// Moving particles [first, first + count): x' = w = v + correction (correction null when no
/// selected term provides one, e.g. XSPH's eq. 29), v' = a.
struct MotionState {
  std::array<double*, 3> x{}, v{};
  std::array<const double*, 3> a{}, correction{};
  std::size_t first = 0, count = 0;
  double w(int d, std::size_t i) const { return v[d][i] + (correction[0] != nullptr ? correction[d][i] : 0.0); }
};

/// A first-order variable over particles [first, first + count).
struct ScalarState {
  std::string name;  ///< the value's field name (integrators key their own fields on it)
  double* value = nullptr;
  const double* rate = nullptr;
  bool proportional = false;  ///< see StateLayout::Scalar
  std::size_t first = 0, count = 0;
};

/// Views of the integrated state; valid until the next Stepper::rates().
struct IntegratedState {
  int dimension = 2;
  std::vector<MotionState> motions;
  std::vector<ScalarState> scalars;
};

/// The update of one step stage in one parallel region (one barrier, at its end, whatever the
/// number of variables): motion(g, d, i, k) for component d of every particle i = first + k of
/// motion group g, then scalar(n, i, k) for every particle of scalar variable n. Each call must
/// read and write row i (and row k of the caller's own per-variable arrays) only.
template <class Motion, class Scalar>
void update_in_parallel(const IntegratedState& state, Motion&& motion, Scalar&& scalar) {
#pragma omp parallel
  {
    for (std::size_t g = 0; g < state.motions.size(); ++g)
      for (int d = 0; d < state.dimension; ++d) {
        const auto first = state.motions[g].first;
        const auto count = static_cast<std::ptrdiff_t>(state.motions[g].count);
#pragma omp for schedule(static) nowait
        for (std::ptrdiff_t k = 0; k < count; ++k)
          motion(g, d, first + static_cast<std::size_t>(k), static_cast<std::size_t>(k));
      }
    for (std::size_t n = 0; n < state.scalars.size(); ++n) {
      const auto first = state.scalars[n].first;
      const auto count = static_cast<std::ptrdiff_t>(state.scalars[n].count);
#pragma omp for schedule(static) nowait
      for (std::ptrdiff_t k = 0; k < count; ++k)
        scalar(n, first + static_cast<std::size_t>(k), static_cast<std::size_t>(k));
    }
  }
}

/// The engine as an integrator sees it.
class Stepper {
 public:
  virtual ~Stepper() = default;
  /// Evaluates the rates at the current state; the engine refreshes first (EOS, halos, cell
  /// binning) when the state may have changed since its last refresh. Returns fresh views.
  virtual IntegratedState rates() = 0;
  /// Views of the state without evaluating rates (valid until the next rates()).
  virtual IntegratedState state() = 0;
  /// Steps completed before this one.
  virtual std::size_t steps() const = 0;
  /// A per-particle field the integrator registered in add_fields() (kept through
  /// reordering, removal and checkpoints).
  virtual double* field(const std::string& name) = 0;
};

}  // namespace sphlab
