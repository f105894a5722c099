// Deck sections every DEM study shares: the simulation settings and the
// materials.
#pragma once

#include <dem/core/material.h>
#include <dem/generate/random_packing.h>
#include <dem/measure/measurement_region.h>
#include <dem/simulation.h>
#include <studies/deck/deck.h>

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace studies
{
  // The deck patterns the study declarations use.
  using dealii::Patterns::Anything;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::Selection;

  /// The largest double, the open upper end of a range pattern.
  constexpr double max_double = std::numeric_limits<double>::max();

  /// A vector of n numbers, "x, y[, z]".
  dealii::Patterns::List vector_pattern(int n);

  /// Points separated by ';', each of dim numbers; between min and max points.
  dealii::Patterns::List points_pattern(int dim, unsigned int min, unsigned int max);

  /// Declare the entries of a PFC servo: `servo gain factor`, `servo maximum
  /// velocity` (default `max_velocity` [m/s]) and `servo integral steps`
  /// (default `integral_steps`; 0: proportional only), with the gain factor
  /// `gain` by default.
  void declare_servo_entries(Deck &deck, const std::string &max_velocity,
                             const std::string &integral_steps = "0", const std::string &gain = "0.5");

  /// Declare the run-control entries of a lab-test study (direct shear,
  /// biaxial, triaxial): equilibrium ratio, maximum stage steps, history
  /// interval, snapshots per test, output directory (default `output`),
  /// progress interval, plots (drawn by scripts/`plot_script`).
  void declare_lab_test_entries(Deck &deck, const std::string &output, const std::string &plot_script);

  /// Declare the specimen entries of a lab-test study: minimum and maximum
  /// radius (uniform by number; defaults given), particle material, wall
  /// material (of `walls`), seed.
  void declare_specimen_entries(Deck &deck, const std::string &minimum_radius,
                                const std::string &maximum_radius, const std::string &walls);

  /// Declare 'minimum radius' and 'maximum radius' (uniform by number).
  void declare_radius_entries(Deck &deck, const std::string &minimum_radius,
                              const std::string &maximum_radius);

  /// Read them; a maximum below the minimum fails naming 'maximum radius'.
  dem::RadiusDistribution read_radius_entries(const Deck &deck);

  /// Declare 'gradation diameters' and 'gradation passing': a gradation by
  /// mass instead of the specimen entries' minimum and maximum radius.
  void declare_gradation_entries(Deck &deck);

  /// The radii of the specimen entries (`radii`, uniform by number) or, where
  /// the gradation entries are given, of that gradation by mass; checked
  /// (deck errors name the key). Plane or spatial by `dimension`. Returns
  /// the radii and their mean diameter: d50 of the gradation, the range's
  /// middle otherwise [m].
  std::pair<dem::RadiusDistribution, double>
  read_gradation_entries(const Deck &deck, dem::RadiusDistribution radii, int dimension);

  /// PFC's ball distribute of a lab-test specimen: porosity (default and
  /// what fills to it), overlap limit, relaxation tolerance and steps.
  void declare_distribution_entries(Deck &deck, const std::string &porosity, const std::string &what);

  struct DistributionEntries
  {
    double      porosity = 0, overlap_limit = 0, relaxation_tolerance = 0;
    std::size_t relaxation_steps = 0;
  };

  /// Read them (in the study's section).
  DistributionEntries read_distribution_entries(Deck &deck);

  /// The servo and run-control entries of a lab-test study, read.
  struct LabTestControls
  {
    double      servo_gain = 0, servo_integral_steps = 0, servo_max_velocity = 0;
    double      equilibrium_ratio = 0;
    std::size_t max_stage_steps = 0, history_interval = 0;
    long        snapshots_per_test = 0;
    std::string output;
    double      progress_interval = 0;
    bool        plots             = false;
  };

  /// Read them (in the study's section); without `servo` the servo entries
  /// (declare_servo_entries()) are not read.
  LabTestControls read_lab_test_entries(Deck &deck, bool servo = true);

  /// Declare `subsection simulation` and one `subsection material NAME` per name.
  void declare_model_sections(Deck &deck, int dim, const std::vector<std::string> &materials);

  /// Whether a study reports the energy account (SimulationSettings::track_energies).
  enum class Energies
  {
    reported,
    not_reported
  };

  /// Read `subsection simulation`; `domain` gets the given domain corners (or
  /// none). A study that reports no energies (`Energies::not_reported`: the lab
  /// tests) runs without the energy account, which saves work in every step.
  template <int dim>
  void read_simulation_section(Deck &deck, dem::SimulationSettings<dim> &settings,
                               std::vector<dem::Vector<dim>> &domain, Energies energies);

  /// The simulation section of a plane model that stands on its base (a
  /// slope, a dam): energies reported, gravity '0, -g' with g > 0 or a deck
  /// error naming `what` ("the slope"). Returns g.
  double read_standing_simulation(Deck &deck, dem::SimulationSettings<2> &settings, const std::string &what);

  /// Material names and their indices in the simulation's table.
  class MaterialTable
  {
  public:
    std::map<std::string, std::uint16_t> index_of;
    std::vector<std::string>             names;

    /// The index of the material named by entry `key` of the current section;
    /// a clear deck error if there is none of that name.
    std::uint16_t index(const Deck &deck, const std::string &key) const;
  };

  /// The entries of declare_specimen_entries(), read and checked.
  struct SpecimenEntries
  {
    dem::RadiusDistribution radii;
    std::uint16_t           particle_material = 0, wall_material = 0;
    std::uint64_t           seed = 0;
  };
  SpecimenEntries read_specimen_entries(const Deck &deck, const MaterialTable &table);

  /// The stiffness number k_n / (sigma d) of a material under the stress
  /// `stress` [Pa] for grains of mean diameter `diameter` [m]: the inverse of
  /// the overlap a contact takes under the stress, over the diameter. NaN for
  /// a material without a normal stiffness (Hertz) or under the deformability
  /// method (an effective modulus).
  double stiffness_number(const dem::Material &material, double stress, double diameter);

  /// Read the material sections into `materials`.
  MaterialTable read_material_sections(Deck &deck, const std::vector<std::string> &names,
                                       std::vector<dem::Material> &materials);

  /// Declare one `subsection region NAME` (centre, radius) per name; `centre`
  /// says what the centre is measured from.
  void declare_region_sections(Deck &deck, int dim, const std::vector<std::string> &names,
                               const std::string &centre);

  /// The regions of the region sections, centres as given.
  template <int dim>
  std::vector<dem::MeasurementRegion<dim>> read_region_sections(Deck                           &deck,
                                                                const std::vector<std::string> &names);

  /// Write the gradation curve of particles of radii `radii` to `file`
  /// (atomically): the mass fraction of particles with a smaller diameter
  /// against the diameter, one row per particle (CSV, units in the header).
  template <int dim>
  void write_gradation(const std::string &file, std::vector<double> radii);

  /// Put a domain check around the model: the given domain, or the box around
  /// walls and particles enlarged by its own size on every side.
  template <int dim>
  void set_domain(dem::Simulation<dim> &sim, const std::vector<dem::Vector<dim>> &domain);
} // namespace studies
