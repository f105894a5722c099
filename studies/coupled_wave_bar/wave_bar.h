// The coupled wave bar (COUPLING.md, T-C3): a plane P pulse through a strip
// far field - DEM zone - far field. The set-up (geometry, materials, the
// pulse) is kept apart from the model that runs it.
#pragma once

#include <coupling/coupled_model.h>

#include <mpi.h>

#include <cstddef>
#include <string>
#include <vector>

namespace studies::coupled
{
  /// The strip and its pulse. The DEM zone is a square lattice of discs: along
  /// the strip a chain whose 1D modulus is the contact stiffness k and whose
  /// density is m / (2 r)^2; the far field has the same (lambda = mu,
  /// lambda + 2 mu = k). Lateral motion is fixed (a plane wave), the ends
  /// are dashpots.
  struct WaveBarSetup
  {
    double radius       = 0.01; ///< of the discs [m]
    double stiffness    = 1e6;  ///< contact stiffness k [N/m]
    double disc_density = 2650; ///< [kg/m^3]
    double cell         = 0.1;  ///< element size [m]
    double length = 6, height = 0.2;
    double dem_begin = 2, dem_end = 4;
    double pulse_centre = 1.2, pulse_width = 0.2, pulse_strain = 1e-3; ///< Gaussian in strain
    double band_elements = 2;                                          ///< band width in elements
    double alpha_min     = 0.05;                                       ///< the weight's clamp
    bool   coupled       = true; ///< false: the same strip all far field
    /// DEM steps per far-field step (0: as many as the two stable steps'
    /// ratio asks) and the far field's step (0: the coupled model's choice;
    /// all FE: that of the lattice).
    unsigned int subcycles = 1;
    double       time_step = 0;
    /// Ends fixed along the strip instead of dashpots (the pulse goes back
    /// and forth), and the run's length in transits of the strip (0: until
    /// just before the far end's echo reaches the back probe).
    bool   fixed_ends = false;
    double transits   = 0;
    /// The lattice's spacing along the strip is 2 r (1 - prestrain); the
    /// prestressed state is held by dead loads, so that contacts do not open
    /// where the motion pulls (a linear lattice for tensile strains below it).
    /// With fixed ends the pulse starts as a velocity alone: half of it goes
    /// each way, the left half in tension.
    double prestrain = 0;
    /// ParaView output of both sides of a coupled run every this many
    /// seconds into `paraview_directory` (0 or no directory: none).
    double      paraview_interval = 0;
    std::string paraview_directory;

    double density() const;    ///< of the lattice and the far field [kg/m^3]
    double wave_speed() const; ///< P-wave speed [m/s]
    /// Where the probes are: behind the pulse (what comes back) and past the DEM zone.
    double back_probe() const { return pulse_centre - 4 * pulse_width; }
    double through_probe() const { return dem_end + 1; }
  };

  /// What a run measured.
  struct WaveBarResult
  {
    /// The probes every far-field step (the velocities of the half step, at its middle).
    std::vector<double> time, back_velocity, through_velocity;
    double              initial_energy = 0; ///< of the pulse [J]
    /// Energy past the back probe in the windows of each band's echo, over
    /// the pulse's (the second band's echo window also holds the first's
    /// second echo, of second order).
    double reflected_first = 0, reflected_second = 0;
    double peak = 0, arrival = 0; ///< transmitted peak velocity [m/s] and its time [s]
    double peak_exact = 0, arrival_exact = 0;
    /// Largest change of the ledger's balance while the pulse is inside
    /// (with dashpot ends: before it reaches the far one), over the pulse's energy.
    double       ledger_drift         = 0;
    double       coupling_dissipation = 0; ///< over the pulse's energy
    double       non_affinity         = 0; ///< the monitor's largest value (a smooth wave: small)
    std::size_t  n_particles = 0, n_steps = 0;
    double       time_step = 0, end_time = 0; ///< the far field's step [s]
    unsigned int subcycles  = 1;
    double       wall_clock = 0; ///< of the run [s]
    /// Largest |G U - R u| before each displacement constraint [m].
    std::vector<double>      displacement_residual;
    coupling::CoupledTimings timings; ///< of the coupled model's steps
    /// The energy ledger at each far-field step (coupled runs) [J].
    std::vector<coupling::EnergyLedger> ledger;
  };

  /// Run the strip on `communicator` (the DEM zone on its rank 0). The
  /// run ends before the echo of the far end reaches the back probe.
  WaveBarResult run_wave_bar(const WaveBarSetup &setup, MPI_Comm communicator);

  /// sqrt(sum (a - b)^2 / sum c^2) over a's probe times, with b (the
  /// reference's history at the back or the through probe) and c (its
  /// through probe) interpolated linearly at them.
  double probe_difference(const WaveBarResult &a, const WaveBarResult &reference, bool back);
} // namespace studies::coupled
