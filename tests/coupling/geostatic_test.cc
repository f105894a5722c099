// The coupled geostatic state (COUPLING.md, T-C6): a DEM block settled under
// gravity in a box, set into far-field ground under gravity with its in-situ
// stress (K0), its walls taken away. The residual force and moment of each
// particle at rest (the band's split of the weight and of the contact
// forces, the walls' support at its outer edge) are held as dead loads
// (CoupledModel::hold_current_state), the counterpart of the far field's
// dynamics being measured from its static state; after that coupled
// initialisation and 1e4 undamped steps the largest particle speed stays
// below 1e-6 of the shear-wave speed and the far field's nodes drift less
// than 1e-4 of the mean diameter. Without the dead loads the band hands the
// DEM block's weight to a far field whose static stress already carries it,
// and the block sinks. The contacts resist rolling (PFC's rrlinear): the
// discs at the band's outer edge hang on their contacts and dead loads alone,
// and without it some of them roll off (measured: 6e-5 of the shear-wave
// speed in 2D).
#include <coupling/coupled_model.h>
#include <dem/contact/rolling_linear_law.h>
#include <fem/meshes.h>
#include <tests/dem/box_walls.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include "coupling_test_helpers.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <vector>

namespace
{
  using namespace dealii;

  constexpr double stiffness = 1e6, disc_density = 2650, g = 9.81;

  /// Ground of elements of size h, n_side across and n_depth deep (the
  /// vertical last), fixed at its base, on rollers at its sides; a DEM block
  /// of a hexagonal (2D) or cubic (3D) lattice from one element above the
  /// base to the surface, one element in from each side, coupled at its
  /// sides and base, free at the surface; band two elements wide. (A square
  /// lattice in 2D will not do: under gravity its horizontal contacts carry
  /// no force, so slip freely, and its discs roll; without the walls it
  /// settled against it buckles.)
  template <int dim>
  struct Geostatic
  {
    const double                                 h      = 0.1;
    const unsigned int                           n_side = dim == 2 ? 10 : 7, n_depth = dim == 2 ? 6 : 5;
    const double                                 radius = dim == 2 ? 0.01 : 0.0125;
    fem::FarField<dim>                           field{MPI_COMM_WORLD, 1};
    dem::Simulation<dim>                         dem;
    std::unique_ptr<coupling::CoupledModel<dim>> model;
    double                                       density = 0, shear_modulus = 0;
    double                                       largest_band_dead_load = 0, largest_inner_dead_load = 0;

    double width() const { return n_side * h; }
    double height() const { return n_depth * h; }
    double weight() const { return disc_density * dem::Dimension<dim>::volume(radius) * g; }
    double shear_speed() const { return std::sqrt(shear_modulus / density); }

    explicit Geostatic(const bool hold)
    {
      // Contacts of normal stiffness k and shear stiffness k / 2 (2D: a
      // hexagonal lattice, lambda = sqrt(3) (k_n - k_s) / 4 and mu = sqrt(3)
      // (k_n + k_s) / 4; 3D: a cubic one, shear modulus k_s / a, a = 2 r,
      // Poisson's ratio taken as 0.25), of their lattice's bulk density.
      const double a = 2 * radius, m = disc_density * dem::Dimension<dim>::volume(radius);
      double       nu = 0.25;
      if constexpr (dim == 2)
        {
          const double lambda = std::sqrt(3.0) * (stiffness - 0.5 * stiffness) / 4,
                       mu     = std::sqrt(3.0) * (stiffness + 0.5 * stiffness) / 4;
          density             = m / (2 * std::sqrt(3.0) * radius * radius);
          shear_modulus       = mu;
          nu                  = lambda / (2 * (lambda + mu));
        }
      else
        {
          density       = m / std::pow(a, 3);
          shear_modulus = 0.5 * stiffness / a;
        }
      const double              k0 = nu / (1 - nu);
      Point<dim>                size;
      std::vector<unsigned int> cells(dim, n_side);
      for (unsigned int d = 0; d < dim; ++d)
        size[d] = width();
      size[dim - 1]  = height();
      cells[dim - 1] = n_depth;
      fem::box<dim>(field.triangulation(), size, cells);
      field.set_zone(0, fem::Zone{"ground", 2 * (1 + nu) * shear_modulus, nu, density});
      for (unsigned int d = 0; d + 1 < dim; ++d)
        {
          field.fix(2 * d, {d});
          field.fix(2 * d + 1, {d});
        }
      field.fix(2 * (dim - 1), {});
      Tensor<1, dim> gravity;
      gravity[dim - 1] = -g;
      field.set_gravity(gravity);

      // The block, settled in its box under gravity with local damping.
      Point<dim> lower, upper = size;
      for (unsigned int d = 0; d < dim; ++d)
        {
          lower[d] = h;
          upper[d] = width() - h;
        }
      lower[dim - 1]         = h;
      upper[dim - 1]         = height();
      dem::Material material = dem::testing::linear_material(2 * stiffness, stiffness, 0.5, 0.0,
                                                             disc_density);
      material.contact.set("rolling friction", 0.1);
      material.contact.fill_defaults(dem::RollingLinearLaw::entries());
      dem.materials.push_back(material);
      std::uint64_t id = 1;
      for (const Point<dim> &x : coupling_test::lattice(lower, upper, 2 * radius))
        {
          dem::Vector<dim> site;
          for (unsigned int d = 0; d < dim; ++d)
            site[d] = x[d];
          dem.particles.add(site, radius, disc_density, 0, id++);
        }
      dem::Vector<dim> wall_lower, wall_upper;
      for (unsigned int d = 0; d < dim; ++d)
        {
          wall_lower[d] = lower[d];
          wall_upper[d] = upper[d];
        }
      dem.walls          = dem::testing::box_walls<dim>(wall_lower, wall_upper, 0,
                                               {"upper " + std::to_string(dim - 1)});
      auto s             = dem.settings();
      s.contact_law      = "rrlinear";
      s.gravity[dim - 1] = -g;
      s.local_damping    = 0.7;
      dem.set_settings(s);
      dem.initialize();
      for (int step = 0; step < 40000 && (step < 100 || dem.unbalanced_ratio() > 1e-7); ++step)
        dem.step();
      EXPECT_LT(dem.unbalanced_ratio(), 1e-7) << "the block did not settle";
      dem.walls.clear();
      for (auto &v : dem.particles.velocity)
        v.setZero();
      s.local_damping = 0;
      dem.set_settings(s);

      std::vector<bool> faces(2 * dim, true);
      faces[2 * dim - 1] = false;
      model              = std::make_unique<coupling::CoupledModel<dim>>(
          dem, field, coupling::OverlapBand<dim>(coupling::DemRegion<dim>::box(lower, upper, faces), 2 * h));
      const double depth_of_base = height();
      model->setup([&](fem::FarField<dim> &f) {
        // Geostatic: sigma_v = -rho g (H - z), sigma_h = K0 sigma_v.
        f.set_initial_stress([=](const Point<dim> &x) {
          fem::Stress  stress;
          const double v = -density * g * (depth_of_base - x[dim - 1]);
          for (unsigned int d = 0; d < 3; ++d)
            stress[d][d] = k0 * v;
          stress[dim - 1][dim - 1] = v;
          return stress;
        });
      });
      if (hold)
        {
          const double largest = model->hold_current_state();
          // Inside: beyond the band and the contacts with its particles.
          const auto &band = model->coupler().band();
          for (std::size_t p = 0; p < dem.particles.size(); ++p)
            {
              Point<dim> x;
              for (unsigned int d = 0; d < dim; ++d)
                x[d] = dem.particles.position[p][d];
              double &in = band.region().depth(x) < band.width() + 4 * radius ? largest_band_dead_load
                                                                              : largest_inner_dead_load;
              in         = std::max(in, model->dead_loads()[p].norm());
            }
          EXPECT_DOUBLE_EQ(largest, std::max(largest_band_dead_load, largest_inner_dead_load));
        }
      model->tie();
    }

    /// Run n steps; the largest particle speed over them and the largest
    /// change of a far-field nodal displacement.
    std::pair<double, double> run(const int n)
    {
      const auto start = field.dynamic_displacement();
      double     speed = 0;
      for (int step = 0; step < n; ++step)
        {
          model->step();
          for (const auto &v : dem.particles.velocity)
            speed = std::max(speed, v.norm());
        }
      auto moved = field.dynamic_displacement();
      moved -= start;
      return {speed, moved.linfty_norm()};
    }
  };

  template <int dim>
  void geostatic_state_is_held(const int n_steps)
  {
    // Straight from the walls: the particles that leaned on them now lean on
    // the far field through the band alone, and move.
    Geostatic<dim> raw(false);
    const double   cs = raw.shear_speed(), d = 2 * raw.radius, w = raw.weight();
    const auto [raw_speed, raw_drift] = raw.run(n_steps / 10);
    std::cout << dim << "D: " << raw.dem.particles.size()
              << " particles; straight from the walls, largest speed " << raw_speed / cs
              << " c_s, far-field drift " << raw_drift / d << " d in " << n_steps / 10 << " steps\n";

    // Held: the band's residual (the split of the weight and the stresses,
    // the walls' support at its outer edge) is of the order of a particle's
    // weight times the depth over the band's width; inside, what the
    // settling left.
    Geostatic<dim> held(true);
    std::cout << dim << "D held: largest dead load " << held.largest_band_dead_load / w << " (band), "
              << held.largest_inner_dead_load / w << " (inside) of a particle's weight\n";
    EXPECT_GT(held.largest_band_dead_load, 0.5 * w);
    if constexpr (dim == 2) // (the 3D block is all band and its neighbours)
      EXPECT_LT(held.largest_inner_dead_load, 1e-3 * w);
    const auto [speed, drift] = held.run(n_steps);
    std::cout << dim << "D held: largest speed " << speed / cs << " c_s, far-field drift " << drift / d
              << " d over " << n_steps << " steps\n";
    // T-C6.
    EXPECT_LT(speed, 1e-6 * cs);
    EXPECT_LT(drift, 1e-4 * d);
    EXPECT_GT(raw_speed, 1e3 * speed);

    // The ledger with the dead loads and moments: a small smooth motion of
    // the held block (one half sine across and over the depth, the discs
    // spinning with it). The dead loads work many times its energy (they are
    // of the order of a weight), and the balance holds to 1e-3 of that
    // energy in 2D (T-C4's closure; measured 4e-5). In 3D it holds to 1.5e-3
    // (the same without gravity or spin: not the dead loads'; unexplained),
    // within the 4e-3 of the 3D coupled block's ledger (coupled_model_test).
    auto  &p      = held.dem.particles;
    double energy = 0;
    for (std::size_t k = 0; k < p.size(); ++k)
      {
        const double shape = 1e-6 * cs * std::sin(M_PI * p.position[k][0] / held.width()) *
                             std::sin(M_PI * p.position[k][dim - 1] / held.height());
        p.velocity[k].setConstant(shape);
        p.spin[k].setConstant(shape / held.radius);
        energy += 0.5 * p.mass[k] * p.velocity[k].squaredNorm() +
                  0.5 * p.inertia[k] * p.spin[k].squaredNorm();
      }
    held.model->tie();
    held.model->step();
    const auto dead_work = [&] {
      const dem::EnergyAccount e = held.dem.energy();
      return held.model->ledger().dem_work - e.body_work - e.wall_work;
    };
    const double first = held.model->ledger().balance(), first_work = dead_work();
    double       ledger_drift = 0, work = 0;
    for (int step = 0; step < n_steps / 5; ++step)
      {
        held.model->step();
        ledger_drift = std::max(ledger_drift, std::abs(held.model->ledger().balance() - first));
        work         = std::max(work, std::abs(dead_work() - first_work));
      }
    std::cout << dim << "D ledger: drift " << ledger_drift / energy << ", dead loads' work up to "
              << work / energy << " of the motion's energy over " << n_steps / 5 << " steps\n";
    EXPECT_GT(work, 100 * energy); // (without their term the balance would drift by it)
    EXPECT_LT(ledger_drift, (dim == 2 ? 1e-3 : 4e-3) * energy);
  }
} // namespace
TEST(CoupledGeostatic, SettledBlockStaysAtRest2D) { geostatic_state_is_held<2>(10000); }
TEST(CoupledGeostatic, SettledBlockStaysAtRest3D) { geostatic_state_is_held<3>(10000); }
