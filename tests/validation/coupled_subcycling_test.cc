// T-C5 at length (COUPLING.md): the wave bar with 64 DEM steps per far-field
// step gives the probe histories of one to 1 % (L2), and over 1e6 DEM steps
// of a pulse going back and forth between fixed ends the displacement
// residual of the band does not grow.
#include <studies/coupled_wave_bar/wave_bar.h>
#include <studies/far_field/far_field_common.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

using namespace studies::coupled;

TEST(CoupledSubcycling, SixtyFourSubstepsGiveTheHistoriesOfOne)
{
  studies::far_field::ensure_mpi();
  WaveBarSetup s;
  const auto   one     = run_wave_bar(s, MPI_COMM_WORLD);
  s.subcycles          = 64;
  s.time_step          = one.time_step;
  const auto   many    = run_wave_bar(s, MPI_COMM_WORLD);
  const double through = probe_difference(many, one, false), back = probe_difference(many, one, true);
  std::cout << "m = 64: L2 difference " << through << " (through), " << back << " (back)\n";
  EXPECT_LT(through, 0.01);
  EXPECT_LT(back, 0.01);
  EXPECT_LT(many.ledger_drift, 1e-4);
}

TEST(CoupledSubcycling, NoDisplacementResidualGrowthOverAMillionDemSteps)
{
  studies::far_field::ensure_mpi();
  WaveBarSetup s;
  s.fixed_ends = true;
  s.prestrain  = 2 * s.pulse_strain;
  s.subcycles  = 64;
  // 1e6 DEM steps, 64 per far-field step (the far field at 0.8 of its stable step).
  WaveBarSetup probe = s;
  probe.transits     = 0.01;
  const double dt    = run_wave_bar(probe, MPI_COMM_WORLD).time_step;
  s.transits         = 1e6 / 64 * dt * s.wave_speed() / s.length;
  const auto  r      = run_wave_bar(s, MPI_COMM_WORLD);
  const auto &e      = r.displacement_residual;
  ASSERT_GT(e.size() * 64, 990000u);
  const std::size_t tenth     = e.size() / 10;
  const double      first     = *std::max_element(e.begin(), e.begin() + tenth);
  const double      last      = *std::max_element(e.end() - tenth, e.end());
  const double      amplitude = s.pulse_strain * s.pulse_width; // of the pulse's displacement [m]
  std::cout << "residual: first tenth " << first << " m, last tenth " << last << " m; ledger drift "
            << r.ledger_drift << ", " << r.wall_clock << " s\n";
  EXPECT_LT(last, 1e-9 * amplitude);
  EXPECT_LT(last, 10 * first + 1e-12 * amplitude);
  EXPECT_LT(r.ledger_drift, 1e-3);
}
