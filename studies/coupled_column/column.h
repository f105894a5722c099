// The coupled soil column (COUPLING.md, T-C7): a column of ground on a
// compliant base shaken by a vertically incident shear wave, its middle third
// a DEM zone inside the far field. The set-up (geometry, materials, the
// input) is kept apart from the model that runs it.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace studies::coupled
{
  /// The column and its ground. The DEM zone is a square lattice of discs
  /// whose vertical chains carry the shear through their contacts' shear
  /// springs: its shear modulus is the contact's shear stiffness k (times
  /// the vertical spacing over the diameter) and its density m over the
  /// cell of a disc; the far field has the same (Poisson's ratio 0.25).
  /// Only horizontal motion: the discs' vertical motion and spin are fixed,
  /// as is the far field's vertical motion on its boundary. The lattice is
  /// prestressed vertically (held by dead loads) so that its contacts stay
  /// closed and their friction does not slip under the shaking.
  struct ColumnSetup
  {
    double       radius       = 0.01; ///< of the discs [m]
    double       stiffness    = 1e6;  ///< normal and shear stiffness k of a contact [N/m]
    double       disc_density = 2650; ///< [kg/m^3]
    double       friction     = 1;    ///< contact friction coefficient
    double       prestrain    = 2e-3; ///< vertical spacing 2 r (1 - prestrain)
    double       cell         = 0.1;  ///< element size [m]
    double       height = 3, width = 0.2;
    double       rock_speed    = 109.6; ///< shear wave speed of the rock under the column [m/s]
    double       rock_density  = 2497;  ///< [kg/m^3]
    double       band_elements = 2, alpha_min = 0.05;
    unsigned int subcycles = 0;    ///< DEM steps per far-field step (0: as the stable steps ask)
    bool         coupled   = true; ///< false: the same column all far field
    double       time_step = 0;    ///< the far field's step (0: the coupled model's, or its stable one)
    double       duration  = 6;    ///< [s]
    /// ParaView output of both sides of a coupled run every this many
    /// seconds into `paraview_directory` (0 or no directory: none).
    double      paraview_interval = 0;
    std::string paraview_directory;
    /// The incident (upgoing) wave's velocity at the base [m/s].
    std::function<double(double)> incident;

    double dem_begin() const { return height / 3; }
    double dem_end() const { return 2 * height / 3; }
    double shear_modulus() const; ///< of the lattice and the far field [Pa]
    double density() const;       ///< [kg/m^3]
    double shear_speed() const;   ///< [m/s]
    double first_resonance() const { return shear_speed() / (4 * height); }
    /// rho Vs / (rho_r Vr).
    double impedance_ratio() const { return density() * shear_speed() / (rock_density * rock_speed); }
  };

  /// What a run measured.
  struct ColumnResult
  {
    /// The surface velocity every far-field step (of the half step, at its middle).
    std::vector<double> time, surface;
    double              peak_velocity = 0, peak_acceleration = 0; ///< at the surface
    std::size_t         n_particles = 0;
    double              time_step = 0, wall_clock = 0;
    unsigned int        subcycles         = 1;
    double              largest_dead_load = 0; ///< that holds the prestressed lattice [N]
    double              non_affinity      = 0; ///< the monitor's largest value
  };

  /// Run the column on `communicator` (the DEM zone on its rank 0); `progress`
  /// (if set) is called now and then with the simulated time.
  ColumnResult run_column(const ColumnSetup &setup, MPI_Comm communicator,
                          const std::function<void(double)> &progress = {});
} // namespace studies::coupled
