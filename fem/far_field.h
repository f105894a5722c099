// The finite-element far field: small-strain continuum on a distributed
// deal.II mesh, static equilibrium with PETSc (CG + algebraic multigrid) and
// explicit dynamics with a lumped mass, dashpot boundaries and seismic input.
#pragma once

#include <fem/zone.h>

#include <deal.II/base/index_set.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace fem
{
  /// Traction on a boundary from the point and the outward unit normal [Pa].
  template <int dim>
  using TractionFunction =
      std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &, const dealii::Tensor<1, dim> &)>;

  /// A stress field (3D components; in 2D the zz entry is the out-of-plane stress).
  template <int dim>
  using StressFunction = std::function<Stress(const dealii::Point<dim> &)>;

  /// An incident velocity history [m/s] against time [s].
  template <int dim>
  using VelocityHistory = std::function<dealii::Tensor<1, dim>(double)>;

  /// What a linear solve did.
  struct SolveReport
  {
    bool         converged         = true;
    unsigned int newton_iterations = 0; ///< linear solves
    unsigned int iterations        = 0; ///< Krylov iterations, all solves
    double       relative_residual = 0; ///< out-of-balance force / that of the first iteration
    std::size_t  yielding_points   = 0; ///< quadrature points on the yield surface at the end
  };

  /// A boundary with Lysmer-Kuhlemeyer dashpots: traction -rho c_p (v.n) n -
  /// rho c_s (v - (v.n) n); with an incident wave also the traction
  /// 2 rho (c_p (v_i.n) n + c_s (v_i - (v_i.n) n)) (a compliant base).
  template <int dim>
  struct AbsorbingBoundary
  {
    dealii::types::boundary_id boundary = 0;
    /// Of the medium beyond the boundary; density and speeds all 0: those of
    /// the zone of each face's cell (layered ground).
    double               density = 0;
    double               p_speed = 0;
    double               s_speed = 0;
    VelocityHistory<dim> incident_velocity; ///< empty: only dashpots
  };

  /**
   * The far field. Set the mesh (through triangulation()), the zones by
   * material id, the boundary conditions and loads, then setup(); then
   * static solves and/or dynamic steps. Displacement is the total since
   * setup(); stress is the total (initial stress plus its increments).
   */
  template <int dim>
  class FarField
  {
  public:
    FarField(MPI_Comm communicator, unsigned int degree);

    dealii::parallel::distributed::Triangulation<dim>       &triangulation() { return triangulation_; }
    const dealii::parallel::distributed::Triangulation<dim> &triangulation() const { return triangulation_; }
    const dealii::DoFHandler<dim>                           &dof_handler() const { return dof_handler_; }
    const dealii::Mapping<dim>                              &mapping() const { return *mapping_; }
    MPI_Comm                                                 communicator() const { return communicator_; }
    unsigned int                                             degree() const { return degree_; }

    /// The zone of cells with material id `id`.
    void        set_zone(dealii::types::material_id id, const Zone &zone);
    const Zone &zone(dealii::types::material_id id) const;

    /// Zero displacement of `components` (0 = x, ...) on boundary `b`.
    void fix(dealii::types::boundary_id b, const std::vector<unsigned int> &components);
    /// Prescribed total displacement (of `components`, empty: all) on
    /// boundary `b`, reached in the next static solve; fixed during dynamics.
    void prescribe(dealii::types::boundary_id                                        b,
                   std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &)> displacement,
                   const std::vector<unsigned int>                                  &components = {});
    /// A traction on boundary `b` (static loads and, if kept, dynamic ones).
    void set_traction(dealii::types::boundary_id b, TractionFunction<dim> traction);
    /// The far field's share of mass, stiffness and weight at a point: 1 -
    /// alpha in an overlap band (COUPLING.md, section 2), in (0, 1]; evaluated
    /// at the quadrature points for the stiffness and the loads and at the
    /// nodes for the lumped mass, there as seen from inside each cell (the
    /// share may jump across a cell face). Set before setup(); empty: 1
    /// everywhere.
    void set_share(std::function<double(const dealii::Point<dim> &)> share) { share_ = std::move(share); }
    /// Gravitational acceleration [m/s^2] (body force rho g).
    void set_gravity(const dealii::Tensor<1, dim> &g) { gravity_ = g; }
    /// The stress in place before any load (in-situ stress); call after setup().
    void set_initial_stress(const StressFunction<dim> &stress);

    /// Excavate the cells whose centre satisfies `inside` (after setup()):
    /// they keep `remaining_stiffness` of their stiffness, no plasticity, and
    /// their stress and weight at this moment are released by set_release()
    /// (0: all still there, 1: all gone), reached in the next static solve.
    void excavate(const std::function<bool(const dealii::Point<dim> &)> &inside,
                  double                                                 remaining_stiffness = 1e-6);
    void set_release(double fraction);
    /// Number of excavated cells (all ranks).
    unsigned int n_excavated_cells() const;

    /// Distribute the degrees of freedom and assemble the stiffness matrix.
    void setup();

    /// Bring the model to static equilibrium under the current loads from the
    /// current state: Newton iterations on the displacement increment with
    /// the consistent tangent of the stress update (one linear solve where
    /// all is elastic) and a backtracking line search, until the
    /// out-of-balance force is `relative_tolerance` of the larger of the
    /// external load (body force and tractions) and the first out-of-balance
    /// force. Where Newton steps keep needing a short line search it goes on
    /// with the elastic stiffness for up to 2 `max_iterations` more. Without
    /// convergence the state is left as it was and the report says so.
    SolveReport solve_static(double relative_tolerance = 1e-10, unsigned int max_iterations = 30);
    /// Back to the state after setup(): no displacement, no stress.
    void reset_state();
    /// Accumulated equivalent plastic strain sqrt(2/3 e_p : e_p) per quadrature
    /// point, as for_each_quadrature_point visits them: f(point, value).
    void for_each_plastic_strain(const std::function<void(const dealii::Point<dim> &, double)> &f) const;

    // ------------------------------------------------------------ dynamics
    void add_absorbing_boundary(const AbsorbingBoundary<dim> &boundary);
    /// A free-field boundary (a lateral side of a seismic model): dashpots
    /// of the medium (`density`, wave speeds) against the motion of `column`,
    /// a one-cell-wide model of the same ground with the same base input
    /// standing for the laterally infinite ground, plus the column's stress
    /// (Cundall et al.'s free field, as in FLAC's). The column is advanced
    /// with this field; set it up and start its dynamics first. The side's
    /// points are matched to the column by depth (y in 2D, z in 3D). Density
    /// and speeds all 0: those of the zone of each face's cell.
    void add_free_field(dealii::types::boundary_id b, double density, double p_speed, double s_speed,
                        std::shared_ptr<FarField<dim>> column);
    /// Rayleigh damping C = alpha M + beta K; a change during the dynamics
    /// takes effect at the next step (a larger beta lowers the stable step,
    /// which is not checked again).
    void set_rayleigh_damping(double alpha, double beta);
    /// Lumped masses, dashpots and inputs; velocities start at zero and the
    /// dynamic motion is measured from the current (static) state.
    void start_dynamics();
    /// Largest stable step of the central difference scheme (an upper bound
    /// of the highest frequency by Gershgorin's theorem on M^-1 K), times `safety`.
    double stable_time_step(double safety = 0.9) const;
    /// One step of the central difference scheme.
    void   advance(double dt);
    double time() const { return time_; }
    /// Set the velocity (at the current half step) and displacement of the
    /// dynamic motion from fields (for waves started as initial conditions).
    void
    set_dynamic_state(const std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &)> &displacement,
                      const std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &)> &velocity);
    double kinetic_energy() const;
    /// The lumped mass (after start_dynamics()) and the velocity of the
    /// dynamic motion at the current half step, owned entries.
    const dealii::PETScWrappers::MPI::Vector &lumped_mass() const { return mass_; }
    const dealii::PETScWrappers::MPI::Vector &velocity() const { return velocity_; }
    /// Add `delta` (owned entries) to the velocity of the dynamic motion; the
    /// constrained entries stay as they are (a coupler's correction).
    void correct_velocity(const dealii::PETScWrappers::MPI::Vector &delta);
    /// Both at once: the velocity by `delta` and the displacement by
    /// drift_time times it (a correction of the velocity of the last drift).
    void correct_velocity(const dealii::PETScWrappers::MPI::Vector &delta, double drift_time);
    /// The displacement of the dynamic motion (owned entries), and a
    /// correction of it (and of the total displacement) as for the velocity.
    const dealii::PETScWrappers::MPI::Vector &dynamic_displacement() const { return dynamic_u_; }
    void correct_displacement(const dealii::PETScWrappers::MPI::Vector &delta);
    /// The degrees of freedom this rank owns and those it sees, and the
    /// constraints (fixed and prescribed boundaries).
    const dealii::IndexSet                  &locally_owned_dofs() const { return owned_; }
    const dealii::IndexSet                  &locally_relevant_dofs() const { return relevant_; }
    const dealii::AffineConstraints<double> &constraints() const { return constraints_; }
    /// The stiffness K of the dynamic motion (with the share), owned rows.
    const dealii::PETScWrappers::MPI::SparseMatrix &stiffness_matrix() const { return stiffness_; }
    /// Elastic energy of the dynamic motion, 1/2 u^T K u.
    double strain_energy() const;

    /// A point's cell, its degrees of freedom and shape values there.
    struct ProbedPoint
    {
      std::vector<dealii::types::global_dof_index> dofs;
      std::vector<dealii::Tensor<1, dim>>          values; // shape values
      std::vector<dealii::SymmetricTensor<2, dim>> strains;
      const Zone                                  *zone = nullptr;
    };

    /// Points whose velocity is read every step (histories): each point's cell
    /// and shape values are found once, by the lowest rank that owns it.
    struct PointMonitor
    {
      std::vector<dealii::Point<dim>> points;
      std::vector<bool>               here; // evaluated on this rank
      std::vector<ProbedPoint>        probes;
    };
    /// Throws with the point where one lies outside the mesh.
    PointMonitor monitor(const std::vector<dealii::Point<dim>> &points) const;
    /// Velocities at the monitor's points (all ranks get them; zero before
    /// start_dynamics()).
    std::vector<dealii::Tensor<1, dim>> velocities(const PointMonitor &monitor) const;

    // ---------------------------------------------------------- evaluation
    /// Total displacement / velocity at a point (any rank may ask; all get it).
    dealii::Tensor<1, dim> displacement_at(const dealii::Point<dim> &p) const;
    dealii::Tensor<1, dim> velocity_at(const dealii::Point<dim> &p) const;
    /// Call f(point, stress, JxW) at every quadrature point of the locally owned cells.
    void for_each_quadrature_point(
        const std::function<void(const dealii::Point<dim> &, const Stress &, double)> &f) const;
    /// Total displacement at every locally owned vertex on boundary `b`:
    /// f(vertex, displacement).
    void for_each_boundary_vertex(
        dealii::types::boundary_id                                                             b,
        const std::function<void(const dealii::Point<dim> &, const dealii::Tensor<1, dim> &)> &f) const;
    dealii::types::global_dof_index n_dofs() const { return dof_handler_.n_dofs(); }

    /// Write the fields (displacement, velocity, cell stress, zones, ranks) as
    /// `stem_NNNN.pvtu` with its pieces in `directory`; returns the .pvtu name.
    std::string write_fields(const std::string &directory, const std::string &stem,
                             unsigned int counter) const;

  private:
    /// Stiffness and out-of-balance load (body force + tractions - internal
    /// force of the stress) under `constraints`; either may be skipped. With
    /// an `increment` (ghosted), the stress is the update of the stored one by
    /// that displacement increment, kept in trial_stress_, and the stiffness
    /// is its tangent; returns the number of yielding points.
    std::size_t            assemble_system(const dealii::AffineConstraints<double>  &constraints,
                                           dealii::PETScWrappers::MPI::SparseMatrix *matrix,
                                           dealii::PETScWrappers::MPI::Vector       *rhs,
                                           const dealii::PETScWrappers::MPI::Vector *increment = nullptr,
                                           bool                                      internal  = true);
    dealii::Tensor<1, dim> evaluate_at(const dealii::PETScWrappers::MPI::Vector &ghosted,
                                       const dealii::Point<dim>                 &p) const;

    MPI_Comm                                          communicator_;
    unsigned int                                      degree_;
    dealii::parallel::distributed::Triangulation<dim> triangulation_;
    dealii::FESystem<dim>                             fe_;
    std::unique_ptr<dealii::MappingQ<dim>>            mapping_;
    dealii::DoFHandler<dim>                           dof_handler_;
    dealii::IndexSet                                  owned_, relevant_;
    dealii::AffineConstraints<double>                 constraints_;

    std::map<dealii::types::material_id, Zone>                  zones_;
    std::map<dealii::types::boundary_id, std::vector<unsigned>> fixed_;
    std::map<dealii::types::boundary_id, TractionFunction<dim>> tractions_;
    struct Prescribed
    {
      std::function<dealii::Tensor<1, dim>(const dealii::Point<dim> &)> displacement;
      std::vector<bool>                                                 mask;
    };
    std::map<dealii::types::boundary_id, Prescribed>  prescribed_;
    dealii::Tensor<1, dim>                            gravity_;
    std::function<double(const dealii::Point<dim> &)> share_;
    /// `delta` with its constrained entries zeroed (a correction's free part).
    const dealii::PETScWrappers::MPI::Vector &free_part(const dealii::PETScWrappers::MPI::Vector &delta,
                                                        const char                               *what) const;
    /// The dynamic and total displacement moved by factor times `change`.
    void move_by(double factor, const dealii::PETScWrappers::MPI::Vector &change);
    /// share_ at x (1 without one); throws where it is outside (0, 1].
    double share_at(const dealii::Point<dim> &x) const;

    dealii::PETScWrappers::MPI::SparseMatrix   stiffness_;
    mutable dealii::PETScWrappers::MPI::Vector change_;       // free_part()'s result
    dealii::PETScWrappers::MPI::Vector         displacement_; // owned, total
    mutable dealii::PETScWrappers::MPI::Vector displacement_ghosted_;
    std::vector<Stress>                        stress_; // per cell (active index) and quadrature point
    std::vector<Stress>                        trial_stress_, trial_plastic_strain_; // of the Newton iterate
    std::vector<double>                        plastic_strain_;                      // accumulated equivalent
    std::vector<bool>                          removed_;                             // per active cell
    std::vector<Stress>                        removal_stress_; // per point: stress when excavated
    double                                     release_ = 0, remaining_stiffness_ = 1e-6;
    dealii::PETScWrappers::MPI::Vector         candidate_load_; // external load of a solve
    unsigned int                               n_q_points_ = 0;

    // dynamics
    std::vector<AbsorbingBoundary<dim>> absorbing_;
    struct FreeField
    {
      dealii::types::boundary_id     boundary;
      double                         density, p_speed, s_speed;
      std::shared_ptr<FarField<dim>> column;
      std::vector<ProbedPoint> points; // column points per face quadrature point of the side, in loop order
    };
    std::vector<FreeField> free_fields_;
    void                   add_free_field_loads(dealii::PETScWrappers::MPI::Vector &force);
    /// Shape functions of this (column) field at a point, for free-field
    /// probes; throws where the point is outside the locally owned cells.
    ProbedPoint probe(const dealii::Point<dim> &p) const;
    /// The same where the point lies in a locally owned cell (false elsewhere).
    bool                               probe_if_owned(const dealii::Point<dim> &p, ProbedPoint &out) const;
    double                             rayleigh_alpha_ = 0, rayleigh_beta_ = 0;
    bool                               dynamic_ = false;
    double                             time_    = 0;
    dealii::PETScWrappers::MPI::Vector mass_, dashpot_diagonal_, dynamic_u_, velocity_;
    mutable dealii::PETScWrappers::MPI::Vector velocity_ghosted_;
    double                                     omega_max_  = 0; // bound of the highest angular frequency
    double                                     factors_dt_ = -1;
    dealii::PETScWrappers::MPI::Vector         keep_factor_, force_factor_; // update factors for factors_dt_
    dealii::PETScWrappers::MPI::SparseMatrix   dashpot_off_diagonal_;
    bool                                       has_off_diagonal_ = false;
    std::vector<std::array<dealii::PETScWrappers::MPI::Vector, dim>> input_loads_; // per absorbing boundary
  };
} // namespace fem
