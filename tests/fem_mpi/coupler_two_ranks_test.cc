// Run with two MPI ranks: the overlap coupler on a far field of two ranks
// gives what it gives on one (the band's algebra lives on rank 0, the band
// data travel through the coupler).
#include <coupling/overlap_coupler.h>
#include <fem/meshes.h>

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include "same_as_one_rank.h"

#include <cmath>
#include <vector>

namespace
{
  using namespace dealii;

  /// Band velocities and particle velocities after free-field steps with a
  /// velocity constraint after each, and the energy each constraint removed.
  std::vector<double> coupled_steps(MPI_Comm comm)
  {
    fem::FarField<2> field(comm, 1);
    fem::box<2>(field.triangulation(), Point<2>(8, 8), {8, 8}, 0.1);
    field.set_zone(0, fem::Zone{"ground", 1.0e8, 0.25, 2000});
    field.setup();
    field.start_dynamics();
    field.set_dynamic_state([](const Point<2> &) { return Tensor<1, 2>(); },
                            [](const Point<2> &x) {
                              Tensor<1, 2> v;
                              v[0] = std::sin(x[0]) * 1e-3;
                              v[1] = std::cos(x[1]) * 1e-3;
                              return v;
                            });
    const bool                root = Utilities::MPI::this_mpi_process(comm) == 0;
    std::vector<Point<2>>     positions;
    std::vector<double>       masses;
    std::vector<Tensor<1, 2>> velocities;
    if (root)
      for (unsigned int j = 0; j < 30; ++j)
        for (unsigned int i = 0; i < 30; ++i)
          {
            positions.emplace_back(1.1 + 0.2 * i + 0.05 * (j % 2), 1.1 + 0.2 * j);
            masses.push_back(1.0 + 0.2 * std::sin(0.3 * positions.size()));
            Tensor<1, 2> v;
            v[0] = 1e-3 * std::cos(0.7 * i);
            velocities.push_back(v);
          }
    coupling::CouplerSettings settings;
    settings.min_band_elements = 1.5; // distorted cells
    coupling::OverlapCoupler<2> coupler(
        coupling::OverlapBand<2>(coupling::DemRegion<2>::box(Point<2>(1, 1), Point<2>(7, 7)), 2.0), settings);
    coupler.setup(field, positions, masses);
    const double        dt = field.stable_time_step();
    std::vector<double> values;
    for (unsigned int step = 0; step < 20; ++step)
      {
        field.advance(dt);
        values.push_back(coupler.constrain_velocities(field, velocities).dissipated_energy);
      }
    for (const double v : coupler.band_values(field.velocity()))
      values.push_back(v);
    std::vector<double> flat;
    for (const auto &v : velocities)
      for (unsigned int d = 0; d < 2; ++d)
        flat.push_back(v[d]);
    for (const double v : Utilities::MPI::broadcast(comm, flat, 0))
      values.push_back(v);
    return values;
  }
} // namespace

TEST(TwoRanks, OverlapCouplerMatchesOneRank) { two_ranks::expect_same_as_one_rank(coupled_steps, 1e-12); }
