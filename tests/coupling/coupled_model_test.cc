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

    Block()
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
          coupling::OverlapBand<dim>(coupling::DemRegion<dim>::box(lower, upper, faces), 2 * cell));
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

  template <int dim>
  void rigid_motion()
  {
    Block<dim>     b;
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
  void momentum_is_kept(const int n_steps)
  {
    Block<dim>                             b;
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
    for (int step = 0; step < n_steps; ++step)
      b.model->step();
    EXPECT_GT(b.model->ledger().dem_strain + b.model->ledger().fe_strain, 0);
    // Round-off of the sums over the band, step after step.
    EXPECT_LT((b.momentum() - p0).norm(), 1e-10 * scale) << (b.momentum() - p0);
  }
} // namespace

TEST(CoupledModel, RigidMotionNeedsNoMultipliers2D) { rigid_motion<2>(); }
TEST(CoupledModel, RigidMotionNeedsNoMultipliers3D) { rigid_motion<3>(); }
TEST(CoupledModel, MomentumIsKeptOverTenThousandSteps2D) { momentum_is_kept<2>(10000); }
TEST(CoupledModel, MomentumIsKeptOverManySteps3D) { momentum_is_kept<3>(2000); }
