// What the two-rank tests share: a problem solved on both ranks together and
// on each rank alone.
#pragma once

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace two_ranks
{
  using dealii::Utilities::MPI::n_mpi_processes;
  using dealii::Utilities::MPI::this_mpi_process;

  inline void expect_same(const std::vector<double> &together, const std::vector<double> &alone,
                          double tolerance)
  {
    ASSERT_EQ(together.size(), alone.size());
    double scale = 0;
    for (double v : alone)
      scale = std::max(scale, std::abs(v));
    for (std::size_t k = 0; k < alone.size(); ++k)
      EXPECT_NEAR(together[k], alone[k], tolerance * scale) << "value " << k;
  }

  /// `problem` solved on both ranks together and on each rank alone agrees
  /// within `tolerance` of its largest value.
  inline void expect_same_as_one_rank(std::vector<double> (*problem)(MPI_Comm), double tolerance)
  {
    ASSERT_EQ(n_mpi_processes(MPI_COMM_WORLD), 2u) << "run with mpiexec -np 2";
    MPI_Comm alone;
    MPI_Comm_split(MPI_COMM_WORLD, this_mpi_process(MPI_COMM_WORLD), 0, &alone);
    const std::vector<double> together = problem(MPI_COMM_WORLD);
    const std::vector<double> single   = problem(alone);
    MPI_Comm_free(&alone);
    expect_same(together, single, tolerance);
  }
} // namespace two_ranks
