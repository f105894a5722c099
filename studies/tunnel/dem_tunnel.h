// A tunnel dug out of a ground of discs (plane strain): the discs inside the
// outline removed and replaced by the forces they exerted on the ground
// (PFC's way of releasing the in-situ stress in stages), a rigid lining with
// a gap for the ground loss, and what the stages are measured by: surface
// and subsurface settlement gauges, the opening's boundary, measurement
// circles around the opening and above the crown.
#pragma once

#include <dem/simulation.h>
#include <studies/tunnel/trough.h>
#include <studies/tunnel/tunnel_ground.h>

#include <cstdint>
#include <string>
#include <vector>

namespace studies::tunnel
{
  /// What digging the tunnel out did, and the support that replaces the removed discs.
  struct Excavation
  {
    std::size_t n_removed    = 0;
    double      mass_removed = 0; ///< [kg/m]
    /// The discs that touched a removed one (indices after the removal) and
    /// the force [N] and moment [N m] the removed discs exerted on each at the
    /// last step: the support at no release.
    std::vector<std::size_t>    supported;
    std::vector<dem::Vector<2>> force;
    std::vector<double>         moment;
    /// The lining's outer radius (0: none) [m], and its walls' indices.
    double                   lining_radius = 0;
    std::vector<std::size_t> lining_walls;
  };

  /**
   * Dig the tunnel out of the ground in `sim` (at rest, its contact forces
   * those of the last step): the discs whose centres lie inside the outline
   * are removed (a clump with any pebble's centre inside, whole), their
   * forces on the ground kept as the support. With
   * `lining_gap` not below 0, a rigid ring of `segments` walls of material
   * `wall` is put in the opening, its outer radius `lining_gap` inside the
   * innermost edge of the discs left (walls "lining 0", ...). Throws
   * std::runtime_error where no disc lies inside the outline and
   * std::invalid_argument where the gap leaves no lining.
   */
  Excavation excavate(dem::Simulation<2> &sim, const TunnelGround &ground, double lining_gap,
                      std::uint16_t wall, int segments = 48);

  /// Join the support to the cycle: `factor` (read at every step; 1 at no
  /// release, 0 at full release) times the removed discs' forces and moments
  /// on the discs they touched. Returns the hook's handle.
  std::size_t add_support(dem::Simulation<2> &sim, const Excavation &excavation, const double &factor);

  /// The discs the stages are measured by, fixed at the excavation, with
  /// their positions then. A settlement gauge is a group of discs, its
  /// settlement their median, so that one disc rolling off does not make a
  /// settlement; its place is their mean position.
  struct Gauges
  {
    /// In each stretch of the surface, left to right, the discs whose tops
    /// lie within a largest diameter of the stretch's highest top.
    std::vector<std::vector<std::size_t>> surface;
    std::vector<dem::Vector<2>>           surface_start;
    /// In each stretch, the discs whose centres lie within a largest radius
    /// of the subsurface line (the nearest one where there is none).
    std::vector<std::vector<std::size_t>> subsurface;
    std::vector<dem::Vector<2>>           subsurface_start;
    double                                subsurface_y = 0;
    /// Each gauge's discs' elevations at the start [m].
    std::vector<std::vector<double>> surface_start_y, subsurface_start_y;
    /// The disc nearest the axis in each sector of the opening, by angle
    /// from the springline on the right, anticlockwise; their angles.
    std::vector<std::size_t>    boundary;
    std::vector<dem::Vector<2>> boundary_start;
    std::vector<double>         boundary_angle;
  };

  /// The median settlement (down positive) of the discs `group` from their
  /// elevations `start` [m].
  double median_settlement(const dem::ParticleStore<2> &p, const std::vector<std::size_t> &group,
                           const std::vector<double> &start);

  /// The mean position of the discs `group` [m].
  dem::Vector<2> mean_position(const dem::ParticleStore<2> &p, const std::vector<std::size_t> &group);

  /// Gauges in stretches of `stretch` over the ground's width, the
  /// subsurface line `subsurface_depth` below the surface, `sectors` round
  /// the opening. Throws std::runtime_error where fewer than four surface
  /// gauges or eight boundary sectors hold a disc.
  Gauges make_gauges(const dem::Simulation<2> &sim, const TunnelGround &ground, double stretch,
                     double subsurface_depth, int sectors = 36);

  /// A measurement circle near the opening: its stress in the polar frame
  /// of the tunnel's axis (compression positive) [Pa] and its porosity.
  struct Circle
  {
    std::string    name;
    dem::Vector<2> centre = dem::Vector<2>::Zero();
    double         radial = 0, hoop = 0, shear = 0, porosity = 0;
    /// The major principal stress's angle from the vertical [deg], in [0, 90]:
    /// 0 under the overburden alone, towards 90 where the ground arches.
    double      rotation    = 0;
    std::size_t n_particles = 0;
  };

  /// The circles the study measures: "crown", "springline", "invert" (each
  /// touching the opening), then "above crown 1", ... a column from the
  /// crown to the surface, a radius apart.
  std::vector<dem::Vector<2>> circle_centres(const TunnelGround &ground, double radius,
                                             std::vector<std::string> &names);
  std::vector<Circle>         measure_circles(const dem::Simulation<2> &sim, const TunnelGround &ground,
                                              const std::vector<dem::Vector<2>> &centres,
                                              const std::vector<std::string> &names, double radius);

  /// One stage of the release, measured at its end.
  struct Stage
  {
    double      release = 0; ///< of the support, 0 to 1
    std::size_t steps   = 0;
    double      ratio   = 0;     ///< unbalanced ratio at the end
    bool        at_rest = false; ///< the ratio fell to the stage's in its steps
    /// Settlement (down positive) of each surface and subsurface gauge [m].
    std::vector<double> surface, subsurface;
    GaussianTrough      trough;
    bool                fitted      = false; ///< a trough could be fitted (some settlement)
    double              trough_area = 0;     ///< by the trapezoidal rule [m^2/m]
    /// Mean settlement of the two outermost surface gauges on each side [m].
    double side_settlement = 0;
    /// The opening's convergence integrated round it, sum u_r R dtheta over
    /// the boundary discs' inward radial displacements [m^2/m].
    double tunnel_loss = 0;
    /// Crown settlement, invert heave and mean springline convergence [m].
    double              crown = 0, invert = 0, springline = 0;
    std::vector<Circle> circles;
    /// Porosity of each circle of the lattice (lattice_centres()).
    std::vector<double> lattice;
    /// Load of the ground on the lining [N/m] and its contacts.
    double      lining_load     = 0;
    std::size_t lining_contacts = 0;
  };

  /// Centres of circles of `radius` on a square lattice of spacing 2
  /// `radius` over the ground: each a radius inside the sides and the base,
  /// two radii below the surface (where it stays ground as the surface
  /// settles), none within a radius of the opening. Each samples the
  /// porosity of its cell of (2 radius)^2.
  std::vector<dem::Vector<2>> lattice_centres(const TunnelGround &ground, double radius);

  /// The change of the ground's bulk area that the lattice's porosities
  /// show from `reference` to `stage`: the sum over the cells of
  /// (2 radius)^2 (n - n0) / (1 - n), the solids of each cell kept [m^2/m].
  double lattice_dilation(const Stage &stage, const Stage &reference, double radius);

  /// The stage's settlements, opening, circles and lattice (steps, ratio and
  /// release are the caller's).
  Stage measure_stage(const dem::Simulation<2> &sim, const TunnelGround &ground, const Gauges &gauges,
                      const Excavation &excavation, const std::vector<dem::Vector<2>> &centres,
                      const std::vector<std::string> &names, double circle_radius,
                      const std::vector<dem::Vector<2>> &lattice);

  /// The height over the crown [m] to which the column of circles above it
  /// is loosened: the top of the highest circle, of those in a row from the
  /// crown, whose porosity rose by more than `threshold` from `reference`'s.
  double loosened_height(const TunnelGround &ground, const Stage &stage, const Stage &reference,
                         double threshold, double radius);
  /// As loosened_height(), of the circles whose vertical stress fell below
  /// `relief` (0.9, say) of `reference`'s: the ground over the crown that
  /// hangs on an arch (Terzaghi's arching ratio below `relief`).
  double arch_height(const TunnelGround &ground, const Stage &stage, const Stage &reference, double relief,
                     double radius);

} // namespace studies::tunnel
