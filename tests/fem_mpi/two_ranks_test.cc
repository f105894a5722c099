// Run with two MPI ranks: the same problems solved on both ranks together and
// on each rank alone give the same answers within the solver's tolerance.
#include <fem/far_field.h>
#include <fem/meshes.h>

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include "same_as_one_rank.h"

#include <cmath>
#include <memory>
#include <vector>

namespace
{
  using namespace dealii;
  using two_ranks::expect_same_as_one_rank;

  /// Wall displacements of an excavated opening (K0 = 0.5) at fixed points.
  std::vector<double> opening(MPI_Comm comm)
  {
    fem::FarField<2> field(comm, 2);
    fem::quarter_opening(field.triangulation(), 1.0, 20.0, 8, 4);
    field.triangulation().refine_global(2);
    field.set_zone(0, fem::Zone{"rock", 1.0e9, 0.25, 2600});
    field.fix(2, {1});
    field.fix(3, {0});
    fem::Stress in_situ;
    in_situ[0][0] = -0.5e6;
    in_situ[1][1] = -1.0e6;
    field.set_traction(1, [in_situ](const Point<2> &, const Tensor<1, 2> &n) {
      return Tensor<1, 2>({in_situ[0][0] * n[0], in_situ[1][1] * n[1]});
    });
    field.setup();
    field.set_initial_stress([in_situ](const Point<2> &) { return in_situ; });
    field.solve_static(1e-12);
    std::vector<double> values;
    for (double t : {0.0, 0.3, 0.8, 1.2, M_PI / 2})
      for (double r : {1.0, 2.0, 5.0})
        {
          const Tensor<1, 2> u = field.displacement_at(Point<2>(r * std::cos(t), r * std::sin(t)));
          values.push_back(u[0]);
          values.push_back(u[1]);
        }
    return values;
  }

  /// Surface velocity of a 3D soil column under a shear pulse, every 50 steps.
  std::vector<double> column(MPI_Comm comm)
  {
    fem::FarField<3> field(comm, 1);
    fem::box<3>(field.triangulation(), Point<3>(2, 2, 20), {2, 2, 20});
    const fem::Zone soil{"soil", 1.8e8, 0.25, 1800};
    field.set_zone(0, soil);
    for (unsigned int b = 0; b < 4; ++b)
      field.fix(b, {1, 2});
    field.add_absorbing_boundary({4, 2400, 1700, 1000, [](double t) {
                                    const double s = (t - 0.1) / 0.03;
                                    return Tensor<1, 3>({std::exp(-s * s), 0, 0});
                                  }});
    field.set_rayleigh_damping(0.1, 1e-4);
    field.setup();
    field.start_dynamics();
    const double        dt = field.stable_time_step();
    std::vector<double> values;
    for (unsigned int step = 1; step <= 1000; ++step)
      {
        field.advance(dt);
        if (step % 50 == 0)
          values.push_back(field.velocity_at(Point<3>(1, 1, 20))[0]);
      }
    return values;
  }

  /// Crest velocity of an embankment on two layers with layered free-field
  /// sides (a column on each rank) under a shear pulse, every 50 steps.
  std::vector<double> embankment(MPI_Comm comm)
  {
    const std::vector<double> layers{6, 10};
    const fem::Zone           top{"top", 1.2e8, 0.3, 1800}, deep{"deep", 4.0e8, 0.3, 2000},
        fill{"fill", 2e8, 0.3, 1900};
    auto pulse = [](double t) {
      const double s = (t - 0.1) / 0.03;
      return Tensor<1, 2>({std::exp(-s * s), 0});
    };
    auto column = std::make_shared<fem::FarField<2>>(MPI_COMM_SELF, 2);
    fem::layered_ground(column->triangulation(), 1, layers, 2);
    column->set_zone(0, top);
    column->set_zone(1, deep);
    column->fix(0, {1});
    column->fix(1, {1});
    column->add_absorbing_boundary({2, 2400, 1400, 800, pulse});
    column->setup();
    column->start_dynamics();
    fem::FarField<2> field(comm, 2);
    fem::layered_ground(field.triangulation(), 30, layers, 2, 4, 4, 8);
    field.set_zone(0, top);
    field.set_zone(1, deep);
    field.set_zone(2, fill);
    field.add_absorbing_boundary({2, 2400, 1400, 800, pulse});
    field.add_free_field(0, 0, 0, 0, column);
    field.add_free_field(1, 0, 0, 0, column);
    field.setup();
    field.start_dynamics();
    const double        dt = std::min(field.stable_time_step(), column->stable_time_step());
    std::vector<double> values;
    for (unsigned int step = 1; step <= 1000; ++step)
      {
        field.advance(dt);
        if (step % 50 == 0)
          values.push_back(field.velocity_at(Point<2>(0, 4))[0]);
      }
    return values;
  }

} // namespace

TEST(TwoRanks, StaticSolveMatchesOneRank) { expect_same_as_one_rank(opening, 1e-9); }

TEST(TwoRanks, ExplicitDynamicsMatchesOneRank) { expect_same_as_one_rank(column, 1e-12); }

TEST(TwoRanks, LayeredFreeFieldDynamicsMatchesOneRank) { expect_same_as_one_rank(embankment, 1e-12); }
