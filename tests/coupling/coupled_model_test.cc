// CoupledModel (COUPLING.md, T-C2): a rigid motion of the whole coupled model
// needs multipliers of round-off size, and the linear momentum of the two
// sides together is kept to round-off over many steps of random motion.
#include <coupling/coupled_model.h>
#include <fem/meshes.h>
#include <tests/dem/model_helpers.h>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/component_mask.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace
{
  using namespace dealii;

  constexpr double cell = 0.1, stiffness = 1e6, disc_density = 2650;

  /// A free block of far field [0, 0.8] x [0, 0.2] (x [0, 0.2]) with a DEM
  /// zone of a square or cubic lattice in x in [0.2, 0.6], coupled at both
  /// ends (the whole zone is band).
  template <int dim>
  struct Block
  {
    fem::FarField<dim>                           field{MPI_COMM_WORLD, 1};
    dem::Simulation<dim>                         dem;
    std::unique_ptr<coupling::CoupledModel<dim>> model;
    const double                                 radius = dim == 2 ? 0.01 : 0.0125;

    explicit Block(const coupling::CoupledSettings &settings = {})
    {
      Point<dim>                size;
      std::vector<unsigned int> cells(dim, 2);
      size[0]  = 0.8;
      cells[0] = 8;
      for (unsigned int d = 1; d < dim; ++d)
        size[d] = 0.2;
      fem::box<dim>(field.triangulation(), size, cells);
      const double a = 2 * radius, m = disc_density * dem::Dimension<dim>::volume(radius);
      const double rho = m / std::pow(a, dim), modulus = stiffness / std::pow(a, dim - 2);
      field.set_zone(0, fem::Zone{"lattice", 2.5 * modulus / 3, 0.25, rho});
      dem.materials.push_back(
          dem::testing::linear_material(2 * stiffness, 2 * stiffness, 0.0, 0.0, disc_density));
      std::uint64_t id = 1;
      for (double x = 0.2 + radius; x < 0.6; x += a)
        for (double y = radius; y < 0.2; y += a)
          for (double z = radius; z < (dim == 3 ? 0.2 : 2 * radius); z += a)
            {
              dem::Vector<dim> p;
              p[0] = x;
              p[1] = y;
              if constexpr (dim == 3)
                p[2] = z;
              dem.particles.add(p, radius, disc_density, 0, id++);
            }
      Point<dim> lower, upper = size;
      lower[0] = 0.2;
      upper[0] = 0.6;
      std::vector<bool> faces(2 * dim, false);
      faces[0] = faces[1] = true;
      model               = std::make_unique<coupling::CoupledModel<dim>>(
          dem, field,
          coupling::OverlapBand<dim>(coupling::DemRegion<dim>::box(lower, upper, faces), 2 * cell), settings);
      model->setup();
    }

    /// Linear momentum of both sides (each weighted by its share).
    Tensor<1, dim> momentum() const
    {
      Tensor<1, dim> p;
      for (unsigned int c = 0; c < dim; ++c)
        {
          ComponentMask mask(dim, false);
          mask.set(c, true);
          const IndexSet dofs = DoFTools::extract_dofs(field.dof_handler(), mask) &
                                field.locally_owned_dofs();
          for (const auto i : dofs)
            p[c] += field.lumped_mass()(i) * field.velocity()(i);
        }
      for (std::size_t k = 0; k < dem.particles.size(); ++k)
        for (unsigned int d = 0; d < dim; ++d)
          p[d] += dem.particles.mass[k] * dem.particles.velocity[k][d];
      return p;
    }
  };

  coupling::CoupledSettings with_substeps(const unsigned int m)
  {
    coupling::CoupledSettings s;
    s.subcycles = m;
    return s;
  }

  template <int dim>
  void rigid_motion(const unsigned int m = 1)
  {
    Block<dim> b(with_substeps(m));
    ASSERT_EQ(b.model->subcycles(), m);
    Tensor<1, dim> v;
    v[0] = 0.3;
    v[1] = -0.2;
    b.field.set_dynamic_state([](const Point<dim> &) { return Tensor<1, dim>(); },
                              [v](const Point<dim> &) { return v; });
    for (auto &u : b.dem.particles.velocity)
      for (unsigned int d = 0; d < dim; ++d)
        u[d] = v[d];
    b.model->tie();
    double largest = 0;
    for (int step = 0; step < 500; ++step)
      {
        b.model->step();
        largest = std::max(largest, b.model->last_velocity_constraint().largest_multiplier);
      }
    EXPECT_LT(largest, 1e-10 * v.norm()); // the solver's tolerance, 1e-12, over 500 steps
    for (const auto &u : b.dem.particles.velocity)
      for (unsigned int d = 0; d < dim; ++d)
        EXPECT_NEAR(u[d], v[d], 1e-10 * v.norm());
  }

  template <int dim>
  void momentum_is_kept(const int n_steps, const unsigned int m = 1)
  {
    Block<dim>                             b(with_substeps(m));
    std::mt19937                           rng(5);
    std::uniform_real_distribution<double> speed(-1e-3, 1e-3);
    for (auto &u : b.dem.particles.velocity)
      for (unsigned int d = 0; d < dim; ++d)
        u[d] = speed(rng);
    b.field.set_dynamic_state([](const Point<dim> &) { return Tensor<1, dim>(); },
                              [](const Point<dim> &x) {
                                Tensor<1, dim> u;
                                u[0] = 2e-3 * std::sin(9 * x[0]);
                                u[1] = -1e-3 * std::cos(5 * x[0] + 3 * x[1]);
                                return u;
                              });
    b.model->tie();
    const Tensor<1, dim> p0    = b.momentum();
    double               scale = 0;
    for (std::size_t k = 0; k < b.dem.particles.size(); ++k)
      scale += b.dem.particles.mass[k] * b.dem.particles.velocity[k].norm();
    double first_balance = 0, drift = 0;
    for (int step = 0; step < n_steps; ++step)
      {
        b.model->step();
        if (step == 0)
          first_balance = b.model->ledger().balance();
        drift = std::max(drift, std::abs(b.model->ledger().balance() - first_balance));
      }
    EXPECT_GT(b.model->ledger().dem_strain + b.model->ledger().fe_strain, 0);
    // The constraints take out part of the particles' random motion (the far
    // field cannot carry it: about 8 % of the energy), and the ledger says
    // where it went. It closes to the leapfrog's error for contacts that
    // open and close (measured 1.2e-3 with one substep, 1.8e-3 with four);
    // for linear forces it is exact (the wave bar, T-C4).
    EXPECT_GT(b.model->ledger().coupling_dissipation, 0.04 * first_balance);
    EXPECT_LT(drift, 4e-3 * first_balance)
        << "ledger drift over " << n_steps << " steps of " << m << " substeps";
    // Round-off of the sums over the band, step after step.
    EXPECT_LT((b.momentum() - p0).norm(), 1e-10 * scale) << (b.momentum() - p0);
  }
} // namespace

TEST(CoupledModel, RigidMotionNeedsNoMultipliers2D) { rigid_motion<2>(); }
TEST(CoupledModel, RigidMotionNeedsNoMultipliers3D) { rigid_motion<3>(); }
TEST(CoupledModel, MomentumIsKeptOverTenThousandSteps2D) { momentum_is_kept<2>(10000); }
TEST(CoupledModel, MomentumIsKeptOverManySteps3D) { momentum_is_kept<3>(2000); }
// T-C5: with m DEM steps per far-field step.
TEST(CoupledModel, RigidMotionNeedsNoMultipliersWithSubsteps2D) { rigid_motion<2>(4); }
TEST(CoupledModel, MomentumIsKeptWithSubsteps2D) { momentum_is_kept<2>(2500, 4); }
TEST(CoupledModel, MomentumIsKeptWithSubsteps3D) { momentum_is_kept<3>(500, 4); }

TEST(CoupledModel, TimeStepsAndSubstepsFromTheStableSteps)
{
  // Automatic: the far field's stable step, m its ratio to the DEM's rounded up.
  coupling::CoupledSettings automatic;
  automatic.subcycles = 0;
  Block<2>     a(automatic);
  Block<2>     one;
  const double fe = a.field.stable_time_step(0.8), dem = a.dem.critical_time_step() * 0.8;
  EXPECT_DOUBLE_EQ(one.model->time_step(), std::min(fe, dem));
  EXPECT_EQ(one.model->subcycles(), 1u);
  ASSERT_GT(fe, dem); // (elements of 0.1 m, discs of 0.01 m)
  EXPECT_DOUBLE_EQ(a.model->time_step(), fe);
  EXPECT_EQ(a.model->subcycles(), static_cast<unsigned int>(std::ceil(fe / dem)));
  EXPECT_LE(a.model->dem_time_step(), dem * (1 + 1e-12));
  // The fewest substeps: one fewer would pass the DEM's step.
  ASSERT_GT(a.model->subcycles(), 1u);
  EXPECT_GT(a.model->time_step() / (a.model->subcycles() - 1), dem);
  EXPECT_NEAR(a.model->dem_time_step() * a.model->subcycles(), a.model->time_step(), 1e-15);

  // A far-field step above its stable one, and too few substeps for a given step.
  coupling::CoupledSettings too_long;
  too_long.time_step = 2 * fe / 0.8;
  try
    {
      Block<2> b(too_long);
      FAIL() << "a far-field step above its stable step was taken";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("above its stable step"), std::string::npos) << e.what();
    }
  coupling::CoupledSettings too_few;
  too_few.time_step = 0.9 * fe / 0.8;
  too_few.subcycles = 1;
  ASSERT_GT(too_few.time_step, dem / 0.8);
  try
    {
      Block<2> b(too_few);
      FAIL() << "a DEM step above its critical step was taken";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_NE(std::string(e.what()).find("more substeps"), std::string::npos) << e.what();
    }
}
