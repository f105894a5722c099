// The far field's share of mass and stiffness (1 - alpha in an overlap band):
// a constant share scales mass, stiffness and weight alike (the same static
// displacement and time step), and a linear one is integrated exactly.
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

namespace
{
  using namespace dealii;

  struct Column
  {
    fem::FarField<2> field{MPI_COMM_WORLD, 1};
    Column(const std::function<double(const Point<2> &)> &share, const double distortion = 0.1)
    {
      fem::box<2>(field.triangulation(), Point<2>(4, 10), {4, 10}, distortion);
      field.set_zone(0, fem::Zone{"ground", 1.0e8, 0.3, 2000});
      field.fix(2, {0, 1});
      Tensor<1, 2> g;
      g[1] = -9.81;
      field.set_gravity(g);
      if (share)
        field.set_share(share);
      field.setup();
    }
  };
} // namespace

TEST(FarFieldShare, ConstantShareScalesMassStiffnessAndWeightAlike)
{
  Column full({}), third([](const Point<2> &) { return 0.3; });
  ASSERT_TRUE(full.field.solve_static(1e-12).converged);
  ASSERT_TRUE(third.field.solve_static(1e-12).converged);
  for (const Point<2> &x : {Point<2>(2, 10), Point<2>(0, 5), Point<2>(3.3, 7.1)})
    {
      const Tensor<1, 2> a = full.field.displacement_at(x), b = third.field.displacement_at(x);
      EXPECT_LT((a - b).norm(), 1e-9 * a.norm());
    }
  full.field.start_dynamics();
  third.field.start_dynamics();
  EXPECT_NEAR(third.field.lumped_mass().l1_norm(), 0.3 * full.field.lumped_mass().l1_norm(),
              1e-12 * full.field.lumped_mass().l1_norm());
  EXPECT_NEAR(third.field.stable_time_step(), full.field.stable_time_step(),
              1e-12 * full.field.stable_time_step());
}

TEST(FarFieldShare, LinearShareIsIntegratedExactlyInTheLumpedMass)
{
  // rho * integral of (0.2 + 0.06 y) over [0, 4] x [0, 10] = 2000 * 4 * (2 + 3)
  // (exact with the nodal quadrature on undistorted cells).
  Column linear([](const Point<2> &x) { return 0.2 + 0.06 * x[1]; }, 0);
  linear.field.start_dynamics();
  EXPECT_NEAR(linear.field.lumped_mass().l1_norm() / 2, 2000.0 * 4 * 5, 1e-9 * 40000);
}

TEST(FarFieldShare, AShareOutsideZeroToOneIsRefused)
{
  std::string message;
  try
    {
      Column bad([](const Point<2> &x) { return x[1] > 5 ? 0.0 : 1.0; });
    }
  catch (const std::invalid_argument &e)
    {
      message = e.what();
    }
  EXPECT_NE(message.find("it must lie in (0, 1]"), std::string::npos) << message;
}
