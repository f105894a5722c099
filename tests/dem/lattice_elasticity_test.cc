// Single-element contract checks: the elastic constants of regular packings
// from the contact stiffnesses, against lattice theory.
#include <dem/simulation.h>
#include <tests/dem/model_helpers.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace dem;
using namespace dem::testing;

namespace
{
  /// Average stress over the Voronoi cell (area or volume `cell`) of the
  /// particle nearest `centre`, compression positive:
  /// sigma = -(1 / cell) sum_c (x_c - x_p) (x) F_c.
  template <int dim>
  Eigen::Matrix<double, dim, dim> cell_stress(const Simulation<dim> &sim, const Vector<dim> &centre,
                                              const double cell)
  {
    std::size_t p = 0;
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      if ((sim.particles.position[i] - centre).norm() < (sim.particles.position[p] - centre).norm())
        p = i;
    Eigen::Matrix<double, dim, dim> moment     = Eigen::Matrix<double, dim, dim>::Zero();
    const auto                     &c          = sim.contacts();
    const auto                     &x          = sim.particles.position;
    int                             n_contacts = 0;
    for (std::size_t k = 0; k < c.size(); ++k)
      {
        const std::size_t i = c.pairs.row_of[k], j = c.pairs.column[k];
        if (!c.touching[k] || (i != p && j != p))
          continue;
        const Vector<dim> x_c = 0.5 * (x[i] + x[j]);
        const Vector<dim> f   = i == p ? c.force[k] : Vector<dim>(-c.force[k]);
        moment += (x_c - x[p]) * f.transpose();
        ++n_contacts;
      }
    EXPECT_EQ(n_contacts, 6) << "an interior particle keeps all its contacts";
    return -moment / cell;
  }

  /**
   * The stress increment of a small affine displacement u = eps x imposed in
   * one step (velocities eps x / dt, no spin) on a lattice that was built
   * slightly compressed, so that no contact opens. In both lattices every
   * particle is a centre of symmetry and the contact moments cancel, so the
   * affine field is the exact equilibrium and the rotations stay zero.
   */
  template <int dim>
  Eigen::Matrix<double, dim, dim> affine_stress(Simulation<dim>                       &sim,
                                                const Eigen::Matrix<double, dim, dim> &eps,
                                                const Vector<dim> &centre, const double cell)
  {
    sim.step(); // the prestress
    const auto before = cell_stress(sim, centre, cell);
    for (std::size_t i = 0; i < sim.particles.size(); ++i)
      sim.particles.velocity[i] = eps * sim.particles.position[i] / sim.time_step();
    sim.step();
    return cell_stress(sim, centre, cell) - before;
  }

  /// Spacing of the lattices: diameters less a 1e-4 prestrain.
  constexpr double squeeze = 1 - 1e-4;
} // namespace

// A hexagonal packing of equal discs of diameter d with contact stiffnesses
// k_n, k_s is isotropic, with (affine, rotations zero; e.g. Wang and Mora,
// "Elastic properties of regular lattices", 2008)
//   lambda = sqrt(3)/4 (k_n - k_s),  mu = sqrt(3)/4 (k_n + k_s),
//   E = 2 sqrt(3) k_n (k_n + k_s) / (3 k_n + k_s),  nu = (k_n - k_s) / (3 k_n + k_s)
// (2D, per unit thickness), with k_n, k_s the contact's (two bodies' springs in
// series). Two imposed strains give lambda and mu, hence E and nu, within 2 %
// (what the check asks; measured: E within 2e-4, nu within 1e-4, the order of
// the 1e-4 prestrain the lattice is built with).
TEST(LatticeElasticity, HexagonalDiscPackingHasTheLatticeModulusAndPoissonRatio)
{
  for (const double ratio : {1.0, 0.5, 0.1})
    {
      const double k_body = 2e7, k_n = 0.5 * k_body, k_s = ratio * k_n; // springs in series
      const double r = 1e-3, d = 2 * r;
      auto         build = [&](Simulation<2> &sim) {
        SimulationSettings<2> s;
        s.time_step = 1e-6;
        sim.set_settings(s);
        sim.materials    = {linear_material(k_body, ratio * k_body, 10.0)};
        std::uint64_t id = 0;
        for (int row = 0; row < 9; ++row)
          for (int col = 0; col < 9; ++col)
            sim.particles.add(squeeze * Vector<2>(d * (col + 0.5 * (row % 2)), d * std::sqrt(3.0) / 2 * row),
                                      r, 2630, 0, ++id);
        sim.initialize();
      };
      const Vector<2> centre = squeeze * Vector<2>(4.25 * d, 4 * d * std::sqrt(3.0) / 2);
      const double    cell   = std::sqrt(3.0) / 2 * std::pow(squeeze * d, 2);
      const double    e      = -1e-6; // compression along y
      Eigen::Matrix2d eps_y;
      eps_y << 0, 0, 0, e;
      Simulation<2> a;
      build(a);
      const auto s1 = affine_stress(a, eps_y, centre, cell);
      // sigma (compression positive) = -(lambda tr(eps) I + 2 mu eps)
      const double lambda = -s1(0, 0) / e, lambda_2mu = -s1(1, 1) / e;
      const double mu        = 0.5 * (lambda_2mu - lambda);
      const double E         = 4 * mu * (lambda + mu) / (lambda + 2 * mu);
      const double nu        = lambda / (lambda + 2 * mu);
      const double E_theory  = 2 * std::sqrt(3.0) * k_n * (k_n + k_s) / (3 * k_n + k_s);
      const double nu_theory = (k_n - k_s) / (3 * k_n + k_s);
      EXPECT_NEAR(E, E_theory, 0.02 * E_theory) << "k_s/k_n = " << ratio;
      EXPECT_NEAR(nu, nu_theory, 0.02 * std::max(nu_theory, 0.05)) << "k_s/k_n = " << ratio;
      // Isotropy: a pure shear at 45 degrees gives the same shear modulus.
      Eigen::Matrix2d shear;
      shear << 0, e, e, 0;
      Simulation<2> b;
      build(b);
      const auto s2 = affine_stress(b, shear, centre, cell);
      EXPECT_NEAR(-s2(0, 1) / (2 * e), mu, 0.02 * mu) << "k_s/k_n = " << ratio;
    }
}

// A simple cubic packing of equal spheres of diameter d: C11 = k_n / d,
// C12 = 0, C44 = k_s / (2 d) (cubic symmetry; Young's modulus along an axis
// k_n / d and Poisson's ratio 0).
TEST(LatticeElasticity, SimpleCubicSpherePackingHasTheLatticeModuli)
{
  const double k_body = 2e7, k_n = 0.5 * k_body, k_s = 0.3 * k_n;
  const double r = 1e-3, d = 2 * r;
  auto         build = [&](Simulation<3> &sim) {
    SimulationSettings<3> s;
    s.time_step = 1e-6;
    sim.set_settings(s);
    sim.materials    = {linear_material(k_body, 0.3 * k_body, 10.0)};
    std::uint64_t id = 0;
    for (int a = 0; a < 7; ++a)
      for (int b = 0; b < 7; ++b)
        for (int c = 0; c < 7; ++c)
          sim.particles.add(squeeze * Vector<3>(d * a, d * b, d * c), r, 2630, 0, ++id);
    sim.initialize();
  };
  const Vector<3> centre = Vector<3>::Constant(squeeze * 3 * d);
  const double    cell   = std::pow(squeeze * d, 3);
  const double    e      = -1e-6;
  Eigen::Matrix3d axial  = Eigen::Matrix3d::Zero();
  axial(0, 0)            = e;
  Simulation<3> a;
  build(a);
  const auto s1 = affine_stress(a, axial, centre, cell);
  EXPECT_NEAR(-s1(0, 0) / e, k_n / d, 0.02 * k_n / d);   // C11 = E
  EXPECT_NEAR(s1(1, 1), 0.0, 1e-3 * std::abs(s1(0, 0))); // C12 = 0: nu = 0
  Eigen::Matrix3d shear = Eigen::Matrix3d::Zero();
  shear(0, 1) = shear(1, 0) = e;
  Simulation<3> b;
  build(b);
  const auto s2 = affine_stress(b, shear, centre, cell);
  EXPECT_NEAR(-s2(0, 1) / (2 * e), k_s / (2 * d), 0.02 * k_s / (2 * d)); // C44
}
