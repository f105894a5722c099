// The coupler's cost (issue 26): the coupled wave bar with a DEM zone of about
// 20,000 discs (radius 5 mm in a strip 0.4 m high, the zone 5 m long), its
// time per far-field step split into the DEM's substeps, the far field's step
// and the coupler's work (the constraints at every substep, the ledger, the
// monitor). Prints one Markdown row per number of substeps.
//   bench_coupled_bar [transits] [m ...]   (m = 0: as the stable steps ask)
#include <studies/coupled_wave_bar/wave_bar.h>

#include <deal.II/base/mpi.h>

#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const double                             transits = argc > 1 ? std::atof(argv[1]) : 0.5;
  std::vector<unsigned int>                ms;
  for (int i = 2; i < argc; ++i)
    ms.push_back(static_cast<unsigned int>(std::atoi(argv[i])));
  if (ms.empty())
    ms = {10, 0};
  std::printf(
      "| DEM steps per far-field step | particles | threads | far-field steps | DEM [ms/step] | far field "
      "[ms/step] | coupler [ms/step] | (far field + coupler) / DEM "
      "|\n|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const unsigned int m : ms)
    {
      studies::coupled::WaveBarSetup s;
      s.radius       = 0.005;
      s.height       = 0.4;
      s.dem_end      = 7;
      s.length       = 9;
      s.subcycles    = m;
      s.transits     = transits;
      const auto   r = studies::coupled::run_wave_bar(s, MPI_COMM_WORLD);
      const auto  &t = r.timings;
      const double n = static_cast<double>(t.fe_steps);
      std::printf("| %u | %zu | %d | %zu | %.3f | %.3f | %.3f | %.3f |\n", r.subcycles, r.n_particles,
                  omp_get_max_threads(), t.fe_steps, 1e3 * t.dem / n, 1e3 * t.fe / n, 1e3 * t.coupler / n,
                  (t.fe + t.coupler) / t.dem);
      std::fflush(stdout);
    }
  return 0;
}
