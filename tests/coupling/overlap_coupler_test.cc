// The overlap coupler's projection and multipliers (COUPLING.md, sections 3
// and 4): exact for linear fields (the patch test's projection), round-off
// multipliers for rigid motions, momentum kept and the constraint met, the
// reduced multiplier form equal to the dense A lambda = R v - G V of the
// method, and setup checks that stop with a clear message.
#include <coupling/overlap_coupler.h>
#include <fem/meshes.h>

#include <Eigen/Dense>
#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include "coupling_test_helpers.h"

#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
  using namespace dealii;
  using coupling::DemRegion;
  using coupling::OverlapBand;
  using coupling::OverlapCoupler;
  using coupling_test::error_of;
  using coupling_test::lattice;

  /// A far field [0, size]^dim of unit cells (optionally distorted), in dynamics.
  template <int dim>
  std::unique_ptr<fem::FarField<dim>> unit_cell_field(const unsigned int cells, const double distortion = 0)
  {
    auto       field = std::make_unique<fem::FarField<dim>>(MPI_COMM_WORLD, 1);
    Point<dim> size;
    for (unsigned int d = 0; d < dim; ++d)
      size[d] = cells;
    fem::box<dim>(field->triangulation(), size, std::vector<unsigned int>(dim, cells), distortion);
    field->set_zone(0, fem::Zone{"ground", 1.0e8, 0.25, 2000});
    field->setup();
    field->start_dynamics();
    return field;
  }

  template <int dim>
  Point<dim> corner(const double c)
  {
    Point<dim> p;
    for (unsigned int d = 0; d < dim; ++d)
      p[d] = c;
    return p;
  }

  /// An affine field a + B x with a non-symmetric B.
  template <int dim>
  Tensor<1, dim> affine(const Point<dim> &x)
  {
    Tensor<1, dim> v;
    for (unsigned int i = 0; i < dim; ++i)
      {
        v[i] = 0.3 + 0.1 * i;
        for (unsigned int j = 0; j < dim; ++j)
          v[i] += (0.02 * (i + 1) - 0.013 * j + (i == j ? 0.05 : 0)) * x[j];
      }
    return v;
  }

  /// A rigid motion: a translation and a rotation about the point c.
  template <int dim>
  Tensor<1, dim> rigid(const Point<dim> &x)
  {
    Tensor<1, dim>       v;
    const Tensor<1, dim> r = x - corner<dim>(3.3);
    v[0]                   = 0.7 - 0.2 * r[1];
    v[1]                   = -0.4 + 0.2 * r[0];
    if constexpr (dim == 3)
      {
        Tensor<1, 3> omega;
        omega[0] = 0.1;
        omega[1] = -0.05;
        omega[2] = 0.2;
        v        = cross_product_3d(omega, r);
        v[2] += 0.25;
      }
    return v;
  }

  Tensor<1, 2> vector2(const double x, const double y)
  {
    Tensor<1, 2> v;
    v[0] = x;
    v[1] = y;
    return v;
  }

  /// A coupled band in a unit-cell far field: the DEM region [1, n - 1]^dim,
  /// coupled on all faces, two elements wide; particles on a lattice.
  template <int dim>
  struct BandCase
  {
    std::unique_ptr<fem::FarField<dim>>  field;
    std::unique_ptr<OverlapCoupler<dim>> coupler;
    std::vector<Point<dim>>              positions;
    std::vector<double>                  masses;

    BandCase(unsigned int cells, double spacing, double distortion = 0)
    {
      coupling::CouplerSettings settings;
      settings.min_band_elements = distortion > 0 ? 1.5 : 2; // distorted cells are larger and smaller
      field                      = unit_cell_field<dim>(cells, distortion);
      const auto region          = DemRegion<dim>::box(corner<dim>(1), corner<dim>(cells - 1.0));
      coupler   = std::make_unique<OverlapCoupler<dim>>(OverlapBand<dim>(region, 2.0), settings);
      positions = lattice<dim>(corner<dim>(1), corner<dim>(cells - 1.0), spacing);
      masses.assign(positions.size(), 0.0);
      for (std::size_t p = 0; p < positions.size(); ++p)
        masses[p] = 1.0 + 0.3 * std::sin(1.7 * p); // unequal masses
      coupler->setup(*field, positions, masses);
    }
  };

  template <int dim>
  void projection_reproduces_linear_fields(const double distortion)
  {
    BandCase<dim>               s(dim == 2 ? 8 : 5, dim == 2 ? 0.2 : 0.25, distortion);
    std::vector<Tensor<1, dim>> v(s.positions.size());
    for (std::size_t p = 0; p < v.size(); ++p)
      v[p] = affine(s.positions[p]);
    const std::vector<double> projected = s.coupler->project(v);
    ASSERT_EQ(projected.size(), s.coupler->n_band_dofs());
    double largest = 0, scale = 0;
    for (std::size_t i = 0; i < projected.size(); ++i)
      {
        const double exact = affine(s.coupler->band_dof_points()[i])[s.coupler->band_dof_components()[i]];
        largest            = std::max(largest, std::abs(projected[i] - exact));
        scale              = std::max(scale, std::abs(exact));
      }
    EXPECT_LT(largest, 1e-8 * scale);
  }
} // namespace

TEST(OverlapCoupler, SetupFindsTheBandCellsAndParticles)
{
  BandCase<2> s(8, 0.2);
  const auto &r = s.coupler->report();
  // Region [1, 7]^2, band 2 wide: the cells of [1, 7]^2 outside [3, 5]^2.
  EXPECT_EQ(r.n_cells, 36u - 4u);
  EXPECT_DOUBLE_EQ(r.element_size, 1);
  EXPECT_GE(r.fewest_particles_per_cell, 16u);
  EXPECT_EQ(r.n_dofs, 2u * (49u - 1u)); // the vertices of [1, 7]^2 but the inner (4, 4)
  EXPECT_EQ(r.n_fixed_dofs, 0u);
  std::size_t in_band = 0;
  for (const auto &x : s.positions)
    in_band += s.coupler->band().region().depth(x) < 2 + 1e-9 ? 1 : 0;
  EXPECT_EQ(r.n_particles, in_band); // the band's closure: its cells here
  for (std::size_t p = 0; p < s.positions.size(); ++p)
    EXPECT_DOUBLE_EQ(s.coupler->particle_weights()[p], s.coupler->band().dem_weight(s.positions[p]));
}

TEST(OverlapCoupler, ProjectionIsExactForLinearFields2D) { projection_reproduces_linear_fields<2>(0); }
TEST(OverlapCoupler, ProjectionIsExactForLinearFieldsOnDistortedCells2D)
{
  projection_reproduces_linear_fields<2>(0.2);
}
TEST(OverlapCoupler, ProjectionIsExactForLinearFields3D) { projection_reproduces_linear_fields<3>(0); }

template <int dim>
void rigid_motion_needs_no_multipliers()
{
  BandCase<dim>               s(dim == 2 ? 8 : 5, dim == 2 ? 0.2 : 0.25);
  std::vector<Tensor<1, dim>> v(s.positions.size());
  double                      scale = 0;
  for (std::size_t p = 0; p < v.size(); ++p)
    {
      v[p]  = rigid(s.positions[p]);
      scale = std::max(scale, v[p].norm());
    }
  std::vector<double> fe(s.coupler->n_band_dofs());
  for (std::size_t i = 0; i < fe.size(); ++i)
    fe[i] = rigid(s.coupler->band_dof_points()[i])[s.coupler->band_dof_components()[i]];
  const std::vector<double>         masses = s.coupler->band_values(s.field->lumped_mass());
  const std::vector<double>         fe0    = fe;
  const std::vector<Tensor<1, dim>> v0     = v;
  const auto                        report = s.coupler->constrain(fe, masses, v);
  EXPECT_LT(report.largest_multiplier, 1e-10 * scale);
  EXPECT_LT(report.mismatch, 1e-10 * scale);
  double change = 0;
  for (std::size_t i = 0; i < fe.size(); ++i)
    change = std::max(change, std::abs(fe[i] - fe0[i]));
  for (std::size_t p = 0; p < v.size(); ++p)
    change = std::max(change, (v[p] - v0[p]).norm());
  EXPECT_LT(change, 1e-10 * scale);
  EXPECT_LT(std::abs(report.dissipated_energy),
            1e-18 * s.coupler->report().weighted_dem_mass * scale * scale);
}

TEST(OverlapCoupler, RigidMotionNeedsNoMultipliers2D) { rigid_motion_needs_no_multipliers<2>(); }
TEST(OverlapCoupler, RigidMotionNeedsNoMultipliers3D) { rigid_motion_needs_no_multipliers<3>(); }

template <int dim>
void constraint_keeps_momentum_and_ties_the_fields()
{
  BandCase<dim>                          s(dim == 2 ? 8 : 5, dim == 2 ? 0.2 : 0.25, 0.15);
  std::mt19937_64                        random(42);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Tensor<1, dim>>            v(s.positions.size());
  for (auto &x : v)
    for (unsigned int d = 0; d < dim; ++d)
      x[d] = u(random);
  std::vector<double> fe(s.coupler->n_band_dofs());
  for (auto &x : fe)
    x = u(random);
  const std::vector<double> masses              = s.coupler->band_values(s.field->lumped_mass());
  const auto               &w                   = s.coupler->particle_weights();
  auto                      momentum_and_energy = [&](Tensor<1, dim> &momentum, double &energy) {
    momentum = Tensor<1, dim>();
    energy   = 0;
    for (std::size_t i = 0; i < fe.size(); ++i)
      {
        momentum[s.coupler->band_dof_components()[i]] += masses[i] * fe[i];
        energy += 0.5 * masses[i] * fe[i] * fe[i];
      }
    for (std::size_t p = 0; p < v.size(); ++p)
      {
        momentum += w[p] * s.masses[p] * v[p];
        energy += 0.5 * w[p] * s.masses[p] * v[p].norm_square();
      }
  };
  Tensor<1, dim> p0, p1;
  double         e0, e1;
  momentum_and_energy(p0, e0);
  const auto report = s.coupler->constrain(fe, masses, v);
  momentum_and_energy(p1, e1);
  EXPECT_GT(report.mismatch, 0.1);
  EXPECT_LT((p1 - p0).norm(), 1e-12 * e0);
  EXPECT_GT(report.dissipated_energy, 0);
  EXPECT_NEAR(e0 - e1, report.dissipated_energy, 1e-10 * e0);
  // The band's FE field is now the projection of the particles' (to the
  // solver's tolerance).
  EXPECT_LT(s.coupler->mismatch(fe, v), 1e-8 * report.mismatch);
  // A second constraint has nothing left to do.
  const auto again = s.coupler->constrain(fe, masses, v);
  EXPECT_LT(again.dissipated_energy, 1e-12 * report.dissipated_energy);
}

TEST(OverlapCoupler, ConstraintKeepsMomentumAndTiesTheFields2D)
{
  constraint_keeps_momentum_and_ties_the_fields<2>();
}
TEST(OverlapCoupler, ConstraintKeepsMomentumAndTiesTheFields3D)
{
  constraint_keeps_momentum_and_ties_the_fields<3>();
}

TEST(OverlapCoupler, ReducedFormEqualsTheDenseMultiplierSystem)
{
  // A small band: A lambda = R v - G V with A = G M_F^-1 G + R m^-1 R^T,
  // R = G P, built densely from P's columns (COUPLING.md, section 4).
  BandCase<2>               s(6, 0.22);
  const std::size_t         nb = s.coupler->n_band_dofs();
  const auto               &bp = s.coupler->band_particles();
  const std::size_t         np = bp.size();
  const std::vector<double> mf = s.coupler->band_values(s.field->lumped_mass());
  Eigen::MatrixXd           P(nb, 2 * np);
  std::vector<Tensor<1, 2>> unit(s.positions.size());
  for (std::size_t k = 0; k < np; ++k)
    for (unsigned int d = 0; d < 2; ++d)
      {
        unit[bp[k]][d]                = 1;
        const std::vector<double> col = s.coupler->project(unit);
        unit[bp[k]][d]                = 0;
        for (std::size_t i = 0; i < nb; ++i)
          P(i, 2 * k + d) = col[i];
      }
  Eigen::VectorXd G(nb), md(2 * np);
  for (std::size_t i = 0; i < nb; ++i)
    G(i) = mf[i];
  for (std::size_t k = 0; k < np; ++k)
    md(2 * k) = md(2 * k + 1) = s.coupler->particle_weights()[bp[k]] * s.masses[bp[k]];
  const Eigen::MatrixXd R = G.asDiagonal() * P;
  const Eigen::MatrixXd A = Eigen::MatrixXd(G.cwiseProduct(G).cwiseQuotient(G).asDiagonal()) +
                            R * md.cwiseInverse().asDiagonal() * R.transpose();

  std::mt19937_64                        random(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Tensor<1, 2>>              v(s.positions.size());
  for (auto &x : v)
    x = vector2(u(random), u(random));
  std::vector<double> fe(nb);
  for (auto &x : fe)
    x = u(random);
  Eigen::VectorXd V(nb), vd(2 * np);
  for (std::size_t i = 0; i < nb; ++i)
    V(i) = fe[i];
  for (std::size_t k = 0; k < np; ++k)
    for (unsigned int d = 0; d < 2; ++d)
      vd(2 * k + d) = v[bp[k]][d];
  const Eigen::VectorXd lambda = A.ldlt().solve(R * vd - G.asDiagonal() * V);
  const Eigen::VectorXd V1     = V + G.cwiseInverse().asDiagonal() * (G.asDiagonal() * lambda);
  const Eigen::VectorXd v1     = vd - md.cwiseInverse().asDiagonal() * (R.transpose() * lambda);

  const auto report  = s.coupler->constrain(fe, mf, v);
  double     largest = 0, scale = V.cwiseAbs().maxCoeff();
  for (std::size_t i = 0; i < nb; ++i)
    largest = std::max(largest, std::abs(fe[i] - V1(i)));
  for (std::size_t k = 0; k < np; ++k)
    for (unsigned int d = 0; d < 2; ++d)
      largest = std::max(largest, std::abs(v[bp[k]][d] - v1(2 * k + d)));
  EXPECT_LT(largest, 1e-8 * scale);
  EXPECT_NEAR(report.dissipated_energy, 0.5 * lambda.dot(A * lambda), 1e-8 * report.dissipated_energy);
}

TEST(OverlapCoupler, VelocityConstraintOnAFarField)
{
  BandCase<2> s(8, 0.2);
  s.field->set_dynamic_state([](const Point<2> &) { return Tensor<1, 2>(); },
                             [](const Point<2> &x) { return vector2(std::sin(x[0]), std::cos(x[1])); });
  std::vector<Tensor<1, 2>> v(s.positions.size());
  for (std::size_t p = 0; p < v.size(); ++p)
    v[p] = vector2(0.1 * s.positions[p][1], -0.2);
  const double e0     = s.field->kinetic_energy();
  const auto   report = s.coupler->constrain_velocities(*s.field, v);
  EXPECT_GT(report.dissipated_energy, 0);
  const std::vector<double> fe = s.coupler->band_values(s.field->velocity());
  EXPECT_LT(s.coupler->mismatch(fe, v), 1e-9 * report.mismatch);
  EXPECT_LT(s.field->kinetic_energy(), e0 + report.dissipated_energy);
}

TEST(OverlapCoupler, DisplacementConstraintOnAFarField)
{
  BandCase<2> s(8, 0.2);
  s.field->set_dynamic_state([](const Point<2> &x) { return vector2(1e-3 * x[0] * x[1], 0); },
                             [](const Point<2> &) { return Tensor<1, 2>(); });
  std::vector<Tensor<1, 2>> u(s.positions.size());
  for (std::size_t p = 0; p < u.size(); ++p)
    u[p] = vector2(0, 2e-3 * std::sin(s.positions[p][0]));
  const double   before = s.coupler->mismatch(s.coupler->band_values(s.field->dynamic_displacement()), u);
  const Point<2> node   = s.coupler->band_dof_points()[0];
  const unsigned c      = s.coupler->band_dof_components()[0];
  const double   total0 = s.field->displacement_at(node)[c];
  const double   dyn0   = s.coupler->band_values(s.field->dynamic_displacement())[0];
  const auto     report = s.coupler->constrain_displacements(*s.field, u);
  EXPECT_NEAR(report.mismatch, before, 1e-12);
  EXPECT_GT(before, 1e-3);
  EXPECT_LT(s.coupler->mismatch(s.coupler->band_values(s.field->dynamic_displacement()), u), 1e-8 * before);
  // The total displacement moved with the dynamic one.
  const double moved = s.coupler->band_values(s.field->dynamic_displacement())[0] - dyn0;
  EXPECT_GT(std::abs(moved), 1e-8);
  EXPECT_NEAR(s.field->displacement_at(node)[c] - total0, moved, 1e-12);
}

TEST(OverlapCoupler, NonAffinityMonitorSeesAJumpButNotAnAffineMotion)
{
  BandCase<2>               s(8, 0.2);
  std::vector<Tensor<1, 2>> u(s.positions.size());
  // A translation, and an affine motion: nothing the far field cannot follow.
  for (std::size_t p = 0; p < u.size(); ++p)
    u[p] = vector2(1e-3, -2e-3);
  EXPECT_LT(s.coupler->non_affinity(u).largest, 1e-6);
  for (std::size_t p = 0; p < u.size(); ++p)
    u[p] = affine(s.positions[p]) * 1e-3;
  EXPECT_LT(s.coupler->non_affinity(u).largest, 1e-10);
  // A smooth curved field: small (its curvature over a cell).
  for (std::size_t p = 0; p < u.size(); ++p)
    u[p] = vector2(1e-4 * s.positions[p][1] * s.positions[p][1], 0);
  const double smooth = s.coupler->non_affinity(u).largest;
  EXPECT_LT(smooth, 0.1);
  // A slip line through the middle of the band cells at y = 1.5 (a shear
  // band reaching the band): a step the cells cannot follow, RMS residual over
  // RMS deformation of the best linear fit 0.25 / 0.43 for a step through a
  // cell's middle.
  for (std::size_t p = 0; p < u.size(); ++p)
    u[p] = vector2(s.positions[p][1] > 1.5 ? 1e-3 : 0, 0);
  const auto jump = s.coupler->non_affinity(u);
  EXPECT_GT(jump.largest, 0.4);
  EXPECT_LT(jump.largest, 0.8);
  // In the row of cells the slip line crosses (the centre of its particles'
  // weighted masses, which grow with depth in the band).
  EXPECT_GT(jump.where[1], 1);
  EXPECT_LT(jump.where[1], 2);
}

TEST(OverlapCoupler, SetupStopsWithAClearMessage)
{
  auto                      field  = unit_cell_field<2>(8);
  const auto                region = DemRegion<2>::box(corner<2>(1), corner<2>(7));
  const auto                fine   = lattice<2>(corner<2>(1), corner<2>(7), 0.2);
  const std::vector<double> fine_mass(fine.size(), 1.0);
  // Too few particles per cell (16 needed for 2D Q1).
  {
    const auto        coarse = lattice<2>(corner<2>(1), corner<2>(7), 0.4);
    OverlapCoupler<2> c(OverlapBand<2>(region, 2.0));
    const std::string m = error_of([&] { c.setup(*field, coarse, std::vector<double>(coarse.size(), 1.0)); });
    EXPECT_NE(m.find("holds"), std::string::npos) << m;
    EXPECT_NE(m.find("at least 16 per cell"), std::string::npos) << m;
  }
  // A band one element wide.
  {
    OverlapCoupler<2> c(OverlapBand<2>(region, 1.0));
    const std::string m = error_of([&] { c.setup(*field, fine, fine_mass); });
    EXPECT_NE(m.find("1 elements of 1 m wide; at least 2 are needed"), std::string::npos) << m;
  }
  // A particle outside the region.
  {
    auto moved = fine;
    moved[3]   = Point<2>(7.5, 4);
    OverlapCoupler<2> c(OverlapBand<2>(region, 2.0));
    const std::string m = error_of([&] { c.setup(*field, moved, fine_mass); });
    EXPECT_NE(m.find("particle 3 at (7.5 4) lies outside the DEM region"), std::string::npos) << m;
  }
  // A DEM region that leaves the mesh.
  {
    const auto wide  = DemRegion<2>::box(corner<2>(1), Point<2>(9, 7));
    auto       moved = fine;
    moved[5]         = Point<2>(8.5, 4);
    OverlapCoupler<2> c(OverlapBand<2>(wide, 2.0));
    const std::string m = error_of([&] { c.setup(*field, moved, fine_mass); });
    EXPECT_NE(m.find("particle 5 at (8.5 4) near the band lies outside the far field's mesh"),
              std::string::npos)
        << m;
  }
}

TEST(OverlapCoupler, SetupWarnsWhereTheDensitiesDiffer)
{
  auto         field         = unit_cell_field<2>(8); // 2000 kg/m^3
  const auto   region        = DemRegion<2>::box(corner<2>(1), corner<2>(7));
  const auto   fine          = lattice<2>(corner<2>(1), corner<2>(7), 0.2);
  const double cells         = 32; // the band's unit cells: those of [1, 7]^2 outside [3, 5]^2
  std::size_t  in_band_cells = 0;
  for (const auto &x : fine)
    in_band_cells += std::max(std::abs(x[0] - 4), std::abs(x[1] - 4)) > 1 - 1e-9 ? 1 : 0;
  const auto setup = [&](const double mass) {
    OverlapCoupler<2> c(OverlapBand<2>(region, 2.0));
    return c.setup(*field, fine, std::vector<double>(fine.size(), mass));
  };
  const auto light = setup(1.0);
  EXPECT_EQ(light.n_particles, in_band_cells);
  EXPECT_NEAR(light.dem_density, in_band_cells / cells, 1e-12);
  EXPECT_DOUBLE_EQ(light.fe_density, 2000);
  ASSERT_EQ(light.warnings.size(), 1u);
  std::ostringstream dem_density;
  dem_density << "DEM density " << light.dem_density << " kg/m^3";
  EXPECT_NE(light.warnings[0].find(dem_density.str()), std::string::npos) << light.warnings[0];
  EXPECT_NE(light.warnings[0].find("from the far field's 2000 kg/m^3"), std::string::npos)
      << light.warnings[0];
  // The tolerance, 20 %: 15 % off passes, 25 % (heavier or lighter) warns.
  const double matched = 2000 * cells / in_band_cells;
  EXPECT_TRUE(setup(1.15 * matched).warnings.empty());
  EXPECT_TRUE(setup(0.85 * matched).warnings.empty());
  EXPECT_EQ(setup(1.25 * matched).warnings.size(), 1u);
  EXPECT_EQ(setup(0.75 * matched).warnings.size(), 1u);
  EXPECT_NEAR(setup(1.15 * matched).dem_density, 2300, 1e-9);
}
