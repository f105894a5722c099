// The overlap coupler: the band's particles tied to the far field by a
// mass-weighted projection and Lagrange multipliers (COUPLING.md, sections 3
// and 4; docs/adr/0008-overlap-multipliers.md).
#pragma once

#include <coupling/overlap_band.h>
#include <fem/far_field.h>

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/lac/petsc_precondition.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/solver_control.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace coupling
{
  /// Checks and solver settings of the coupler.
  struct CouplerSettings
  {
    /// Fewest particles in a band cell; 0: 4 x the nodes of an element (16
    /// for 2D Q1, 32 for 3D Q1), so that the projection is well posed.
    unsigned int min_particles_per_cell = 0;
    /// Fewest elements across the band (COUPLING.md: L_o >= 2 h_o).
    double min_band_elements = 2;
    /// eps of the regularisation eps diag(M) of the projection matrix M = N^T W N.
    double regularisation = 1e-12;
    /// Relative residual of the conjugate-gradient solves.
    double tolerance = 1e-12;
    /// Strain below which a band cell counts as not deforming for the
    /// non-affinity monitor (its residual is then measured against this
    /// strain over an element).
    double non_affinity_strain_floor = 1e-5;
    /// Relative difference of the band's DEM and far-field densities above
    /// which setup() warns (a mismatch of impedance reflects waves at the band).
    double density_tolerance = 0.2;
  };

  /// What setup() found.
  struct BandReport
  {
    std::size_t  n_cells = 0, n_dofs = 0, n_particles = 0;
    std::size_t  fewest_particles_per_cell = 0;
    double       element_size              = 0; ///< of the band cells: (mean measure)^(1/dim) [m]
    double       dem_mass = 0, weighted_dem_mass = 0;
    unsigned int n_fixed_dofs = 0; ///< band DoFs with a prescribed motion
    /// Mass per volume of the band cells: of the particles whose centres lie
    /// in them, and of the far field's zones there [kg/m^3].
    double dem_density = 0, fe_density = 0;
    /// What setup() found questionable but not wrong (both numbers in each).
    std::vector<std::string> warnings;
  };

  /// What one constraint did.
  struct ConstraintReport
  {
    /// Kinetic energy the correction removed (1/2 lambda^T A lambda) [J].
    double dissipated_energy = 0;
    /// The kinetic-energy change of each side (their sum is -dissipated_energy) [J].
    double fe_energy_change = 0, dem_energy_change = 0;
    /// Largest |V - P v| over the band's free DoFs before the correction [m/s or m].
    double mismatch = 0;
    /// The multiplier field z = M^-1 G lambda's largest entry (0 where the
    /// two sides already agree).
    double       largest_multiplier = 0;
    unsigned int iterations         = 0; ///< conjugate-gradient iterations, both solves
  };

  /// How far the band's particle motion is from affine, per band cell.
  template <int dim>
  struct NonAffinity
  {
    /// Largest over the band cells of the RMS residual of the best affine fit
    /// of the particles' displacements over the RMS of the fit's deformation
    /// part, at least a tenth of the band's largest and the strain floor over
    /// an element (0: affine; near or above 1: a motion the far field cannot
    /// follow, such as a shear band reaching the band).
    double             largest = 0;
    dealii::Point<dim> where;                         ///< mass centre of that cell's particles
    double             residual = 0, deformation = 0; ///< its two RMS values [m]
    double             largest_deformation = 0;       ///< RMS deformation of the most deformed cell [m]
  };

  /**
   * Ties the particles of an overlap band to a far field. setup() finds the
   * band cells (those whose centre is in the band), the particles in them
   * (by their reference positions, which do not change), the shape values at
   * those positions and the projection matrix M = N^T W N, W = diag(alpha_p
   * m_p). The far field may be on any number of ranks; the particles are
   * on rank 0 (the DEM process), which holds the band's algebra; band data
   * travel through band_values() and the corrections.
   *
   * A constraint (of velocities, or the same of displacements) projects the
   * particle field, V_hat = M^-1 N^T W v, and solves for the multipliers in
   * the reduced form (M + M_F) z = M_F (V_hat - V) (M_F the far field's
   * weighted lumped mass on the band), then V += M_F^-1 M z and
   * v_p -= N(X_p) z: the band's FE field then equals the projection of the
   * particles', linear momentum is kept exactly (the shape functions are a
   * partition of unity) and the kinetic energy drops by 1/2 lambda^T A lambda.
   */
  template <int dim>
  class OverlapCoupler
  {
  public:
    using Vector = dealii::Tensor<1, dim>;

    explicit OverlapCoupler(OverlapBand<dim> band, CouplerSettings settings = {});
    ~OverlapCoupler();

    /// Find the band in `field` (after its setup()) and the particles in it.
    /// The particles' reference positions and masses are given on rank 0 and
    /// are empty elsewhere. Throws std::invalid_argument (on all ranks) where
    /// no cell is in the band, the band is narrower than the set number of
    /// elements, a band cell holds too few particles, a particle lies outside
    /// the DEM region or a particle near the band outside the mesh.
    const BandReport &setup(const fem::FarField<dim> &field, const std::vector<dealii::Point<dim>> &positions,
                            const std::vector<double> &masses);

    const OverlapBand<dim> &band() const { return band_; }
    const BandReport       &report() const { return report_; }
    std::size_t             n_band_dofs() const { return band_dofs_.size(); }

    /// The DEM share alpha of each particle at its reference position (rank 0).
    const std::vector<double> &particle_weights() const { return particle_weights_; }
    /// Indices of the particles tied to the far field (rank 0), increasing.
    const std::vector<std::size_t> &band_particles() const { return band_particles_; }
    /// Support point and component of each band DoF (rank 0).
    const std::vector<dealii::Point<dim>> &band_dof_points() const { return band_dof_points_; }
    const std::vector<unsigned int>       &band_dof_components() const { return band_dof_components_; }

    /// A far-field vector's entries at the band DoFs, in band order (all ranks).
    std::vector<double> band_values(const dealii::PETScWrappers::MPI::Vector &v) const;
    /// Add band-order values (given on rank 0) to a far-field vector's owned entries.
    void add_to(const std::vector<double> &band_values, dealii::PETScWrappers::MPI::Vector &v) const;

    /// The mass-weighted least-squares projection of per-particle vectors
    /// (all particles, in their order) onto the band DoFs (rank 0).
    std::vector<double> project(const std::vector<Vector> &particle_values) const;

    /// The constraint on band vectors (rank 0): FE values at the band DoFs
    /// and per-particle values are corrected in place; `fe_masses` is the far
    /// field's (weighted) lumped mass at the band DoFs. Band DoFs with a
    /// prescribed motion are not changed (the particles are brought to them).
    ConstraintReport constrain(std::vector<double> &fe_values, const std::vector<double> &fe_masses,
                               std::vector<Vector> &particle_values) const;

    /// The velocity constraint on a far field in dynamics and the particles'
    /// velocities (given on rank 0; only the band's are read and changed);
    /// the report is on all ranks. The far field's lumped mass is read at the
    /// first constraint after setup() (it does not change in dynamics). With a
    /// `drift_time`, the far field's displacement also moves by drift_time
    /// times its velocity correction (a correction of the velocity that the
    /// last step's drift used).
    ConstraintReport constrain_velocities(fem::FarField<dim> &field, std::vector<Vector> &particle_velocities,
                                          double drift_time = 0) const;

    /// The same on displacements (the drift constraint G U - R u_D = 0 of
    /// COUPLING.md, section 4): the far field's dynamic displacement and the
    /// particles' displacements from their reference positions; the report's
    /// energy is 0.
    ConstraintReport constrain_displacements(fem::FarField<dim>  &field,
                                             std::vector<Vector> &particle_displacements) const;

    /// The non-affinity monitor (COUPLING.md, section 3) of per-particle
    /// displacements from the reference positions (all particles; rank 0).
    /// `reference_deformation`: a deformation [m] that counts as large (the
    /// largest seen so far in a run), a tenth of which is the floor as well.
    NonAffinity<dim> non_affinity(const std::vector<Vector> &particle_displacements,
                                  double                     reference_deformation = 0) const;

    /// The last constraint's correction of the far field at the band DoFs
    /// (band order, all ranks).
    const std::vector<double> &last_correction() const { return last_correction_; }
    /// The far field's stiffness restricted to the band DoFs (rows and
    /// columns) times band values (all ranks; setup() takes it from the far
    /// field).
    void band_stiffness_times(const std::vector<double> &x, std::vector<double> &y) const;

    /// Largest |V - P v| over the band's free DoFs (rank 0).
    double mismatch(const std::vector<double> &fe_values, const std::vector<Vector> &particle_values) const;

  private:
    struct Entry
    {
      std::uint32_t dof; // band index
      double        value;
    };
    /// N^T W u of per-particle vectors (the projection's right-hand side).
    std::vector<double> weighted_sum(const std::vector<Vector> &particle_values) const;
    /// Add band-order values (the same on all ranks) to a far-field vector's owned entries.
    void add_owned(const std::vector<double> &all, dealii::PETScWrappers::MPI::Vector &v) const;
    /// (M + eps diag(M)) x.
    std::vector<double> projection_times(const std::vector<double> &x) const;
    /// A conjugate-gradient solver kept for one band matrix.
    struct Solver
    {
      std::unique_ptr<dealii::SolverControl>           control;
      std::unique_ptr<dealii::PETScWrappers::SolverCG> cg;
    };
    /// Solve a band system with its solver; returns the iterations.
    unsigned int     solve(const dealii::PETScWrappers::SparseMatrix       &matrix,
                           const dealii::PETScWrappers::PreconditionJacobi &jacobi, Solver &solver,
                           const std::vector<double> &rhs, std::vector<double> &x) const;
    void             build_constraint_matrix(const std::vector<double> &fe_masses) const;
    ConstraintReport constrain_field(fem::FarField<dim> &field, bool velocities,
                                     std::vector<Vector> &particle_values, double drift_time) const;

    OverlapBand<dim> band_;
    CouplerSettings  settings_;
    BandReport       report_;
    MPI_Comm         communicator_ = MPI_COMM_SELF;
    bool             root_         = true;

    // all ranks: the band DoFs in band order and those this rank owns
    std::vector<dealii::types::global_dof_index> band_dofs_;
    std::vector<std::uint32_t>                   owned_band_;
    std::vector<bool>                            fixed_;

    // rank 0
    std::vector<double>             particle_weights_;
    std::vector<std::size_t>        band_particles_;
    std::vector<double>             band_particle_mass_; // alpha_p m_p of the band particles
    std::vector<std::uint32_t>      band_particle_cell_; // its band cell (numbered as received)
    std::vector<dealii::Point<dim>> band_reference_;     // its reference position
    std::uint32_t                   n_located_cells_ = 0;
    std::vector<std::uint32_t>      entry_start_; // per band particle, into entries_
    std::vector<Entry>              entries_;
    std::vector<dealii::Point<dim>> band_dof_points_;
    std::vector<unsigned int>       band_dof_components_;
    std::vector<double>             projection_diagonal_; // diag(M), unregularised

    std::unique_ptr<dealii::PETScWrappers::SparseMatrix>               projection_; // M + eps diag(M)
    mutable std::unique_ptr<dealii::PETScWrappers::SparseMatrix>       constraint_; // M + eps diag(M) + M_F
    std::unique_ptr<dealii::PETScWrappers::PreconditionJacobi>         projection_jacobi_;
    mutable std::unique_ptr<dealii::PETScWrappers::PreconditionJacobi> constraint_jacobi_;
    // Kept between calls (no allocation per step): the band solves' vectors
    // (rank 0) and a correction of the far field (its layout).
    mutable dealii::PETScWrappers::MPI::Vector work_in_, work_out_, correction_;
    mutable std::vector<double>                constraint_masses_;
    mutable std::vector<double>                last_correction_;
    mutable Solver                             projection_solver_, constraint_solver_; // (rank 0)
    mutable std::vector<double>                band_masses_;         // the lumped mass at the band DoFs
    mutable const fem::FarField<dim>          *masses_of_ = nullptr; // of this field
    // all ranks: the band block of the far field's stiffness, by rows
    std::vector<std::uint32_t> stiffness_start_;
    std::vector<Entry>         stiffness_entries_;
  };
} // namespace coupling
