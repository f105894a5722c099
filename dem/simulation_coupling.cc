// What a coupler needs of a Simulation: shares of mass and contact stiffness,
// velocities set from outside, external work (COUPLING.md, section 6).
#include <dem/simulation.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dem
{
  template <int dim>
  void Simulation<dim>::set_shares(const std::vector<double> &shares)
  {
    if (shares.size() != particles.size())
      {
        std::ostringstream s;
        s << "set_shares: one share per particle expected (" << particles.size() << "), " << shares.size()
          << " given";
        throw std::invalid_argument(s.str());
      }
    for (std::size_t i = 0; i < shares.size(); ++i)
      if (!(shares[i] > 0) || !(shares[i] <= 1))
        {
          std::ostringstream s;
          s << "set_shares: the share of particle " << i << " is " << shares[i] << "; it must lie in (0, 1]";
          throw std::invalid_argument(s.str());
        }
    if (!bonds_.empty() || !clumps.empty())
      throw std::invalid_argument(
          "set_shares: a coupled model's particles may not be bonded or clumped (yet)");
    bool shared = false;
    for (std::size_t i = 0; i < shares.size(); ++i)
      {
        // The particle's own mass is mass / old share.
        const double factor = shares[i] / particles.share[i];
        particles.mass[i] *= factor;
        particles.inverse_mass[i] /= factor;
        particles.inertia[i] *= factor;
        particles.inverse_inertia[i] /= factor;
        particles.share[i] = shares[i];
        shared             = shared || shares[i] != 1;
      }
    particles.shared = shared;
    // The contact stiffness and masses changed: a new time-step estimate.
    request_rebuild();
  }

  template <int dim>
  void Simulation<dim>::evaluate_forces()
  {
    if (!initialized_)
      initialize();
    if (needs_rebuild())
      rebuild();
    compute_forces();
  }

  template void Simulation<2>::evaluate_forces();
  template void Simulation<3>::evaluate_forces();
  template <int dim>
  void Simulation<dim>::velocities_changed(const std::vector<std::size_t> &changed)
  {
    double fastest = 0;
    for (const std::size_t i : changed)
      fastest = std::max(fastest, particles.velocity[i].norm());
    max_speed_ = std::max(max_speed_, fastest);
  }

  template void Simulation<2>::velocities_changed(const std::vector<std::size_t> &);
  template void Simulation<3>::velocities_changed(const std::vector<std::size_t> &);
  template void Simulation<2>::set_shares(const std::vector<double> &);
  template void Simulation<3>::set_shares(const std::vector<double> &);
} // namespace dem
