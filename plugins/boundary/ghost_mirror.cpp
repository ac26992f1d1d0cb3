// Ghost (mirror) particle walls (paper eqs. 31-35). Every fluid particle closer than the
// kernel support to a wall gets a mirror image through it; a particle near two (three) walls
// on different axes also gets corner ghosts through each combination of them (paper Fig. 1,
// "outside corner"). Ghosts copy m, rho and P of their particle (P_g = P_i); velocities:
//   no_slip   u_g = 2 u_w - u_i = -u_i, for side and corner ghosts alike (resting walls);
//   free_slip the normal component of each wall crossed is reversed, tangential ones kept.
// Pressure: "mirror" is the paper's P_g = P_i. With gravity it gives a zero pressure gradient
// at the wall, so particles next to a floor sink until squeezed against their ghosts;
// "hydrostatic" adds the hydrostatic difference between particle and ghost,
// P_g = P_i + rho0 g . (x_g - x_i) (Colagrossi & Landrini 2003's pressure extension), rho_g = rho_i.
// Ghosts are rebuilt from the fluid state at every refresh and never integrated.
// The mirror force vanishes as a particle reaches its own ghost (grad W = 0 at r = 0), so a
// particle driven at a wall can cross it. crossing = "reflect" puts such a particle back at
// its mirror image with the normal velocity reversed (a safety net, counted in
// run_summary.json as wall_corrections); "none" (paper) leaves it, and it is lost.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>

#include "sphlab/interfaces.hpp"

namespace sphlab {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

class GhostMirror : public Boundary {
 public:
  GhostMirror(const Params& params, const SceneContext& context)
      : walls_(context.walls),
        reach_(context.support_radius),
        no_slip_(params.string("slip") == "no_slip"),
        hydrostatic_(params.string("pressure") == "hydrostatic"),
        reflect_(params.string("crossing") == "reflect"),
        rho0_gravity_{context.rho0 * context.gravity[0], context.rho0 * context.gravity[1],
                      context.rho0 * context.gravity[2]} {
    // The box of the particles farther than the reach from every wall, shrunk by a margin
    // beyond the round-off of (x - wall) so that no particle inside it is near a wall.
    for (const Wall& wall : walls_) {
      const double margin = 1e-12 * (std::abs(wall.position) + reach_);
      if (wall.side == 0)
        inner_lo_[wall.axis] = std::max(inner_lo_[wall.axis], wall.position + reach_ + margin);
      else
        inner_hi_[wall.axis] = std::min(inner_hi_[wall.axis], wall.position - reach_ - margin);
    }
  }

  std::size_t enforce(ParticleSet& particles) const override {
    if (!reflect_) return 0;
    const std::size_t n = particles.fluid_count();
    auto x = particles.vector_field(ParticleSet::position_names());
    auto v = particles.vector_field(ParticleSet::velocity_names());
    std::size_t corrected = 0;
    for (const Wall& wall : walls_) {
      double* position = x[wall.axis];
      double* velocity = v[wall.axis];
      const double sign = wall.outward_normal_sign();
      for (std::size_t i = 0; i < n; ++i) {
        if ((position[i] - wall.position) * sign <= 0) continue;  // inside
        position[i] = 2.0 * wall.position - position[i];
        if (velocity[i] * sign > 0) velocity[i] = -velocity[i];
        ++corrected;
      }
    }
    return corrected;
  }

  void update_ghosts(ParticleSet& particles) const override {
    const int D = particles.dimension();
    const std::size_t particle_count = particles.fluid_count();
    // One parallel region. Pass 1: for each particle, the near walls per axis (at most one
    // per axis is mirrored at a time; a channel narrower than 2 kappa h can have two on one
    // axis), thread t over particles [n t / T, n (t + 1) / T). Then one thread sizes the halo
    // range, and each thread fills its own ghosts after those of the threads before it: the
    // ghost order is the serial one on any thread count.
    found_.resize(static_cast<std::size_t>(omp_get_max_threads()));
    const ParticleSet& positions = particles;
    const auto x_read = positions.vector_field(ParticleSet::position_names());
    GhostTargets out;
    std::exception_ptr failure;  // from the halo resize: rethrown after the region
#pragma omp parallel
    {
      const auto thread = static_cast<std::size_t>(omp_get_thread_num());
      const auto threads = static_cast<std::size_t>(omp_get_num_threads());
      auto& found = found_[thread].ghosts;
      found.clear();
      for (std::size_t i = particle_count * thread / threads; i < particle_count * (thread + 1) / threads; ++i)
        find_ghosts(D, x_read, i, found);
#pragma omp barrier
#pragma omp single
      {
        try {
          std::size_t total = 0;
          for (std::size_t t = 0; t < threads; ++t) total += found_[t].ghosts.size();
          particles.resize_halos(total);
          out = GhostTargets(particles);
        } catch (...) {
          failure = std::current_exception();
        }
      }
      if (!failure) {
        std::size_t first = 0;
        for (std::size_t t = 0; t < thread; ++t) first += found_[t].ghosts.size();
        for (std::size_t k = 0; k < found.size(); ++k) fill_ghost(D, out, found[k], first + k);
      }
    }
    if (failure) std::rethrow_exception(failure);
  }

 private:
  struct Ghost {
    std::size_t source;
    int wall[3];  ///< wall mirrored through on each axis, -1 for none
  };
  using GhostList = std::vector<Ghost, CacheLineAllocator<Ghost>>;  // on cache lines: see found_
  /// Where the ghosts are written (the fields after the halo range is sized).
  struct GhostTargets {
    std::array<double*, 3> x{}, v{};
    double *rho = nullptr, *p = nullptr, *mass = nullptr, *c = nullptr;
    std::size_t* source = nullptr;
    std::uint8_t* role = nullptr;
    std::size_t halo_first = 0;
    GhostTargets() = default;
    explicit GhostTargets(ParticleSet& particles)
        : x(particles.vector_field(ParticleSet::position_names())),
          v(particles.vector_field(ParticleSet::velocity_names())),
          rho(particles.field("rho")),
          p(particles.field("p")),
          mass(particles.field("mass")),
          c(particles.has_field("c") ? particles.field("c") : nullptr),
          source(particles.halo_source().data()),
          role(particles.kind()),
          halo_first(particles.persistent_count()) {}
  };

  /// Appends to `found` the ghosts of fluid particle i: every combination choosing, per axis,
  /// no wall or one near wall (not all "none").
  void find_ghosts(int D, const std::array<const double*, 3>& x, std::size_t i, GhostList& found) const {
    bool inner = true;  // most particles: no wall to test
    for (int a = 0; a < D; ++a) inner &= x[a][i] >= inner_lo_[a] && x[a][i] <= inner_hi_[a];
    if (inner) return;
    int near[3][2];
    int count[3] = {0, 0, 0};
    bool any = false;
    for (int w = 0; w < static_cast<int>(walls_.size()); ++w) {
      const Wall& wall = walls_[w];
      const double distance = (x[wall.axis][i] - wall.position) * -wall.outward_normal_sign();
      if (distance >= 0 && distance < reach_) {
        near[wall.axis][count[wall.axis]++] = w;
        any = true;
      }
    }
    if (!any) return;
    int choices[3];
    for (int a = 0; a < 3; ++a) choices[a] = a < D ? count[a] + 1 : 1;
    for (int cz = 0; cz < choices[2]; ++cz)
      for (int cy = 0; cy < choices[1]; ++cy)
        for (int cx = 0; cx < choices[0]; ++cx) {
          if (cx == 0 && cy == 0 && cz == 0) continue;
          const int pick[3] = {cx, cy, cz};
          Ghost g{i, {-1, -1, -1}};
          for (int a = 0; a < D; ++a) g.wall[a] = pick[a] == 0 ? -1 : near[a][pick[a] - 1];
          found.push_back(g);
        }
  }

  /// Writes ghost k of the halo range: the mirror image of its source through its walls.
  void fill_ghost(int D, const GhostTargets& out, const Ghost& g, std::size_t k) const {
    const std::size_t i = g.source;
    const std::size_t ghost = out.halo_first + k;
    out.source[k] = i;
    out.role[ghost] = static_cast<std::uint8_t>(Kind::wall);  // ghosts stand for the wall
    double hydrostatic_difference = 0;
    for (int a = 0; a < D; ++a) {
      const bool mirrored = g.wall[a] >= 0;
      out.x[a][ghost] = mirrored ? 2.0 * walls_[g.wall[a]].position - out.x[a][i] : out.x[a][i];
      // no-slip: every component reversed; free-slip: only the normals of mirrored walls.
      out.v[a][ghost] = (no_slip_ || mirrored) ? -out.v[a][i] : out.v[a][i];
      hydrostatic_difference += rho0_gravity_[a] * (out.x[a][ghost] - out.x[a][i]);
    }
    out.rho[ghost] = out.rho[i];
    out.p[ghost] = hydrostatic_ ? out.p[i] + hydrostatic_difference : out.p[i];
    out.mass[ghost] = out.mass[i];
    if (out.c != nullptr) out.c[ghost] = out.c[i];
  }

  std::vector<Wall> walls_;
  double reach_;
  bool no_slip_;
  bool hydrostatic_;
  bool reflect_;
  double rho0_gravity_[3];
  std::array<double, 3> inner_lo_{-kInfinity, -kInfinity, -kInfinity};
  std::array<double, 3> inner_hi_{kInfinity, kInfinity, kInfinity};
  /// Pass 1's ghosts of one thread, members and elements on cache lines of their own (each
  /// push_back writes them: two threads' in one cache line would share it).
  struct alignas(kCacheLineBytes) ThreadGhosts {
    GhostList ghosts;
  };
  mutable std::vector<ThreadGhosts> found_;  // per thread, reused between refreshes
};

const Registrar<GhostMirror> registrar{
    {"boundary",
     "ghost_mirror",
     "mirror ghost particles through each wall and corner (paper eqs. 31-35)",
     "Zheng & Duan (2010) eqs. 31-35; Libersky et al., J. Comput. Phys. 109 (1993) 67",
     {ParamSpec::choice("slip", "no_slip", {"no_slip", "free_slip"},
                        "no_slip: ghost velocity -u_i (paper); free_slip: only the wall-normal component reversed"),
      ParamSpec::choice("pressure", "mirror", {"mirror", "hydrostatic"},
                        "mirror: P_g = P_i (paper); hydrostatic: P_g = P_i + rho0 g . (x_g - x_i)"),
      ParamSpec::choice(
          "crossing", "none", {"none", "reflect"},
          "none: a particle that crossed a wall is lost (paper); reflect: put back at its mirror image")}}};

}  // namespace
}  // namespace sphlab
