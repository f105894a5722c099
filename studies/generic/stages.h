// Staged loading of the generic study: an ordered list of stages, each with its
// own settings (friction, wall velocities, servo targets, gravity, damping) and
// its own end condition.
#pragma once

#include <dem/simulation.h>
#include <dem/walls/ground_motion.h>
#include <dem/walls/servo_controller.h>
#include <studies/common/bond_entries.h>
#include <studies/common/model_sections.h>
#include <studies/common/stage_loop.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace studies
{
  /// The walls a deck may name: each wall by its own name ("box top"), and a
  /// deck wall by its name for all the walls it made ("box").
  using WallNames = std::map<std::string, std::vector<std::size_t>>;

  /// Declare one `subsection stage NAME` per name.
  void declare_stage_sections(Deck &deck, int dim, const std::vector<std::string> &stages);

  /// One stage as the deck gives it.
  template <int dim>
  struct Stage
  {
    std::string name;
    /// Particle and wall friction set at the start of the stage, by material.
    std::vector<std::pair<std::uint16_t, double>> friction;
    /// Wall velocities set at the start of the stage.
    std::vector<std::pair<std::size_t, dem::Vector<dim>>> velocities;
    /// Walls held at a compressive stress [Pa] by a servo during the stage.
    std::vector<std::pair<std::size_t, double>> servos;
    /// A servo wall's stress is its load over the specimen's extent across the
    /// wall's normal (true), or over the wall's own length or area (false).
    bool   servo_area_from_specimen = true;
    double servo_gain               = 0.5;
    double servo_integral_steps     = 0;
    double servo_max_velocity       = 1;
    /// Walls driven at a constant strain rate [1/s] along their normals.
    std::vector<std::size_t>        strain_rate_walls;
    double                          strain_rate = 0;
    std::optional<dem::Vector<dim>> gravity;
    std::optional<double>           local_damping;
    /// Particles deleted at the start of the stage (PFC's ball delete): those
    /// whose centres lie outside the polygon `delete_outside` and those inside
    /// `delete_inside` (empty: none). The polygons lie in the plane of the
    /// first and the last axis (x, y in 2D; x, z in 3D, extruded along y).
    std::vector<dem::Vector<2>> delete_outside, delete_inside;
    /// Walls shaken together by a base motion (a shaking table) from the
    /// start of the stage: each moves at base_motion->velocity(t) along
    /// base_motion_direction, t the record's time.
    std::vector<std::size_t>         base_motion_walls;
    std::optional<dem::GroundMotion> base_motion;
    dem::Vector<dim>                 base_motion_direction = dem::Vector<dim>::Unit(0);
    /// Bonds installed at the start of the stage (PFC's `contact method
    /// bond`); none when empty: pairs within the gap of the entries whose two
    /// particles are of `bond_materials` (empty: any) and have their centres
    /// inside the region `bond_region` (a circle or sphere; empty: anywhere).
    std::optional<BondEntries> bonds;
    std::vector<std::uint16_t> bond_materials;
    std::string                bond_region;
    dem::Vector<dim>           bond_region_centre = dem::Vector<dim>::Zero();
    double                     bond_region_radius = 0;

    // End conditions: whichever comes first (0 or empty: not used).
    double      duration        = 0; ///< simulated time [s]
    std::size_t steps           = 0;
    double      target_ratio    = 0; ///< with every servo within servo_tolerance
    double      servo_tolerance = 0.01;
    /// Wall travel since the start of the stage [m].
    std::vector<std::pair<std::size_t, double>> displacements;
    /// Strain 1 - L/L0 between the centres of two walls, L0 at the start of the stage.
    std::vector<std::size_t> strain_walls;
    double                   strain = 0;
  };

  /// Read the stage sections, checking names of materials, walls and regions.
  template <int dim>
  std::vector<Stage<dim>> read_stages(Deck &deck, const std::vector<std::string> &names,
                                      const MaterialTable &materials, const WallNames &walls,
                                      const std::vector<dem::MeasurementRegion<dim>> &regions);

  /**
   * Carries a Simulation through its stages: begin() applies a stage's
   * settings, update() (an end-of-step hook) drives its servos, finished() says
   * whether and why it ended.
   */
  template <int dim>
  class StageControl
  {
  public:
    /// Apply the settings of `stage` and install its bonds; walls under servo
    /// or strain-rate control in the previous stage and not under servo in this
    /// one stop.
    void begin(dem::Simulation<dim> &sim, const Stage<dim> &stage);

    /// Bonds the stage installed at its start.
    std::size_t bonds_installed() const { return bonds_installed_; }

    /// Particles the stage deleted at its start, and their mass [kg].
    std::size_t particles_deleted() const { return particles_deleted_; }
    double      mass_deleted() const { return mass_deleted_; }

    /// Drive the stage's servos and its base motion (call at the end of each step).
    void update(dem::Simulation<dim> &sim);

    /// Empty while the stage goes on; otherwise the reason it ended.
    std::string finished(const dem::Simulation<dim> &sim) const;

    /// The share of the stage's end condition reached: that of the condition
    /// nearest to ending it (negative: none can be told).
    double share(const dem::Simulation<dim> &sim);

    /// Largest relative servo error at the last update (0 without servos).
    double servo_error() const;

    /// The stage's servos, in its order, and the wall each drives.
    const std::vector<dem::ServoController<dim>> &servos() const { return servos_; }
    const std::vector<std::size_t>               &servo_walls() const { return servo_walls_; }

    const Stage<dim> *stage() const { return stage_; }

  private:
    /// Delete the particles of the stage's polygons (begin()).
    void delete_particles(dem::Simulation<dim> &sim);
    /// The base motion's walls moved at its velocity over the next step.
    void drive_base(dem::Simulation<dim> &sim) const;

    const Stage<dim>                           *stage_ = nullptr;
    std::vector<dem::ServoController<dim>>      servos_;
    std::vector<dem::StrainRateController<dim>> strain_rates_;
    std::vector<std::size_t>                    servo_walls_;
    /// Walls under servo or strain-rate control: they stop when the stage ends.
    std::vector<std::size_t>      driven_walls_;
    std::vector<dem::Vector<dim>> start_displacement_;
    double                        start_time_        = 0;
    std::size_t                   start_step_        = 0;
    double                        start_length_      = 0;
    std::size_t                   bonds_installed_   = 0;
    std::size_t                   particles_deleted_ = 0;
    double                        mass_deleted_      = 0;
    SettleShare                   settle_share_;
  };
} // namespace studies
