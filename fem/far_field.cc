#include <fem/far_field.h>
#include <fem/mohr_coulomb.h>

#include <deal.II/base/function.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_precondition.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <petscsys.h>
#include <petscvec.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace fem
{
  using namespace dealii;

  namespace
  {
    /// In-plane strain embedded in 3D (plane strain: zero out-of-plane components).
    template <int dim>
    Stress embed(const SymmetricTensor<2, dim> &e)
    {
      Stress s;
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = i; j < dim; ++j)
          s[i][j] = e[i][j];
      return s;
    }

    /// The in-plane part of a 3D stress.
    template <int dim>
    SymmetricTensor<2, dim> in_plane(const Stress &s)
    {
      SymmetricTensor<2, dim> t;
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = i; j < dim; ++j)
          t[i][j] = s[i][j];
      return t;
    }

    /// A vector-valued deal.II function from a lambda.
    template <int dim>
    class LambdaField : public Function<dim>
    {
    public:
      explicit LambdaField(std::function<Tensor<1, dim>(const Point<dim> &)> f)
          : Function<dim>(dim), f_(std::move(f))
      {
      }
      double value(const Point<dim> &p, const unsigned int component) const override
      {
        return f_(p)[component];
      }
      void vector_value(const Point<dim> &p, Vector<double> &values) const override
      {
        const Tensor<1, dim> v = f_(p);
        for (unsigned int d = 0; d < dim; ++d)
          values[d] = v[d];
      }

    private:
      std::function<Tensor<1, dim>(const Point<dim> &)> f_;
    };

    /// Call f(cell, face) for every face on boundary `b` of the locally owned cells.
    template <int dim, typename F>
    void for_each_boundary_face(const DoFHandler<dim> &dofs, types::boundary_id b, const F &f)
    {
      for (const auto &cell : dofs.active_cell_iterators())
        if (cell->is_locally_owned())
          for (const unsigned int face : cell->face_indices())
            if (cell->face(face)->at_boundary() && cell->face(face)->boundary_id() == b)
              f(cell, face);
    }

    /// The medium beyond a boundary face: as given, or (density 0) that of
    /// the face's cell zone.
    struct Medium
    {
      double density, p_speed, s_speed;
    };
    Medium medium_beyond(const double density, const double p_speed, const double s_speed,
                         const Zone &cell_zone)
    {
      if (density > 0)
        return {density, p_speed, s_speed};
      return {cell_zone.density, cell_zone.p_wave_speed(), cell_zone.s_wave_speed()};
    }

    /// w = x / y entry by entry (PETSc).
    void pointwise_divide(PETScWrappers::MPI::Vector &w, const PETScWrappers::MPI::Vector &x,
                          const PETScWrappers::MPI::Vector &y)
    {
      const PetscErrorCode ierr = VecPointwiseDivide(w, x, y);
      AssertThrow(ierr == 0, ExcPETScError(ierr));
    }
  } // namespace

  template <int dim>
  FarField<dim>::FarField(MPI_Comm communicator, unsigned int degree)
      : communicator_(communicator), degree_(degree), triangulation_(communicator),
        fe_(FE_Q<dim>(degree), dim), mapping_(std::make_unique<MappingQ<dim>>(degree)),
        dof_handler_(triangulation_)
  {
    if (degree < 1 || degree > 2)
      throw std::invalid_argument("far field: element degree must be 1 (Q1) or 2 (Q2), got " +
                                  std::to_string(degree));
  }

  template <int dim>
  void FarField<dim>::set_zone(types::material_id id, const Zone &zone)
  {
    if (!(zone.youngs_modulus > 0) || !(zone.density > 0) || !(zone.poisson_ratio > -1) ||
        !(zone.poisson_ratio < 0.5))
      throw std::invalid_argument("far field: zone '" + zone.name +
                                  "' needs E > 0, density > 0 and -1 < nu < 0.5");
    zones_[id] = zone;
  }

  template <int dim>
  const Zone &FarField<dim>::zone(types::material_id id) const
  {
    const auto it = zones_.find(id);
    if (it == zones_.end())
      throw std::invalid_argument("far field: no zone for material id " + std::to_string(id));
    return it->second;
  }

  template <int dim>
  void FarField<dim>::fix(types::boundary_id b, const std::vector<unsigned int> &components)
  {
    for (unsigned int c : components)
      if (c >= dim)
        throw std::invalid_argument("far field: displacement component " + std::to_string(c) +
                                    " does not exist in " + std::to_string(dim) + "D");
    auto &list = fixed_[b];
    list.insert(list.end(), components.begin(), components.end());
  }

  template <int dim>
  void FarField<dim>::prescribe(types::boundary_id                                b,
                                std::function<Tensor<1, dim>(const Point<dim> &)> displacement,
                                const std::vector<unsigned int>                  &components)
  {
    std::vector<bool> mask(dim, components.empty());
    for (unsigned int c : components)
      {
        if (c >= dim)
          throw std::invalid_argument("far field: displacement component " + std::to_string(c) +
                                      " does not exist in " + std::to_string(dim) + "D");
        mask[c] = true;
      }
    prescribed_[b] = {std::move(displacement), mask};
  }

  template <int dim>
  void FarField<dim>::set_traction(types::boundary_id b, TractionFunction<dim> traction)
  {
    tractions_[b] = std::move(traction);
  }

  template <int dim>
  void FarField<dim>::setup()
  {
    // Every cell must belong to a zone.
    for (const auto &cell : triangulation_.active_cell_iterators())
      if (cell->is_locally_owned())
        zone(cell->material_id());

    dof_handler_.distribute_dofs(fe_);
    owned_ = dof_handler_.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler_, relevant_);

    constraints_.clear();
    constraints_.reinit(relevant_);
    DoFTools::make_hanging_node_constraints(dof_handler_, constraints_);
    for (const auto &entry : prescribed_)
      VectorTools::interpolate_boundary_values(*mapping_, dof_handler_, entry.first,
                                               Functions::ZeroFunction<dim>(dim), constraints_,
                                               ComponentMask(entry.second.mask));
    for (const auto &[b, components] : fixed_)
      {
        std::vector<bool> mask(dim, false);
        for (unsigned int c : components)
          mask[c] = true;
        VectorTools::interpolate_boundary_values(*mapping_, dof_handler_, b,
                                                 Functions::ZeroFunction<dim>(dim), constraints_,
                                                 ComponentMask(mask));
      }
    constraints_.close();

    DynamicSparsityPattern dsp(relevant_);
    DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
    SparsityTools::distribute_sparsity_pattern(dsp, owned_, communicator_, relevant_);
    stiffness_.reinit(owned_, owned_, dsp, communicator_);

    displacement_.reinit(owned_, communicator_);
    displacement_ghosted_.reinit(owned_, relevant_, communicator_);
    n_q_points_ = QGauss<dim>(degree_ + 1).size();
    stress_.assign(triangulation_.n_active_cells() * n_q_points_, Stress());
    plastic_strain_.assign(stress_.size(), 0.0);
    removed_.clear();
    removal_stress_.clear();
    release_ = 0;
    dynamic_ = false;
    assemble_system(constraints_, &stiffness_, nullptr);
  }

  template <int dim>
  std::size_t FarField<dim>::assemble_system(const AffineConstraints<double>  &constraints,
                                             PETScWrappers::MPI::SparseMatrix *matrix,
                                             PETScWrappers::MPI::Vector       *rhs,
                                             const PETScWrappers::MPI::Vector *increment, bool internal)
  {
    std::size_t                          yielding = 0;
    std::vector<SymmetricTensor<2, dim>> strain(QGauss<dim>(degree_ + 1).size());
    std::vector<SymmetricTensor<4, dim>> tangent(strain.size());
    std::vector<bool>                    plastic_q(strain.size(), false);
    const QGauss<dim>                    quadrature(degree_ + 1);
    const QGauss<dim - 1>                face_quadrature(degree_ + 1);
    FEValues<dim>                        fe_values(*mapping_, fe_, quadrature,
                                                   update_values | update_gradients | update_JxW_values |
                                                       (share_ ? update_quadrature_points : update_default));
    FEFaceValues<dim>                    fe_face(*mapping_, fe_, face_quadrature,
                                                 update_values | update_quadrature_points | update_normal_vectors |
                                                     update_JxW_values);
    const unsigned int                   n = fe_.n_dofs_per_cell();
    FullMatrix<double>                   local_matrix(n, n);
    Vector<double>                       local_rhs(n);
    std::vector<types::global_dof_index> indices(n);
    const FEValuesExtractors::Vector     u(0);
    std::vector<SymmetricTensor<2, dim>> eps(n);
    std::vector<double>                  div(n);

    if (matrix)
      *matrix = 0;
    if (rhs)
      *rhs = 0;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        const bool gone   = !removed_.empty() && removed_[cell->active_cell_index()];
        Zone       z      = zone(cell->material_id());
        double     weight = 1;
        if (gone)
          {
            // An excavated cell: a little stiffness, no strength, the rest
            // of its stress and weight released.
            z.youngs_modulus *= remaining_stiffness_;
            z.plastic = false;
            weight    = 1 - release_;
          }
        const double lambda = z.lame_lambda(), mu = z.shear_modulus();
        local_matrix            = 0;
        local_rhs               = 0;
        const std::size_t first = cell->active_cell_index() * n_q_points_;
        std::fill(plastic_q.begin(), plastic_q.end(), false);
        if (increment)
          {
            fe_values[u].get_function_symmetric_gradients(*increment, strain);
            for (unsigned int q = 0; q < quadrature.size(); ++q)
              {
                const Stress       de     = embed<dim>(strain[q]);
                const StressUpdate update = mohr_coulomb_update(stress_[first + q] + z.elastic_stress(de), z);
                trial_stress_[first + q]  = update.stress;
                trial_plastic_strain_[first + q] = update.plastic_strain;
                plastic_q[q]                     = update.plastic;
                if (update.plastic)
                  {
                    ++yielding;
                    // A little elastic stiffness keeps the apex's zero tangent invertible.
                    tangent[q] = mohr_coulomb_tangent<dim>(stress_[first + q], de, z, update);
                    tangent[q] += 1e-4 * (lambda * outer_product(unit_symmetric_tensor<dim>(),
                                                                 unit_symmetric_tensor<dim>()) +
                                          2 * mu * identity_tensor<dim>());
                  }
              }
          }
        for (unsigned int q = 0; q < quadrature.size(); ++q)
          {
            for (unsigned int i = 0; i < n; ++i)
              {
                eps[i] = fe_values[u].symmetric_gradient(i, q);
                div[i] = trace(eps[i]);
              }
            const double w = fe_values.JxW(q) * (share_ ? share_at(fe_values.quadrature_point(q)) : 1.0);
            const bool   plastic_point = plastic_q[q];
            if (matrix)
              {
                if (plastic_point)
                  for (unsigned int i = 0; i < n; ++i)
                    for (unsigned int j = 0; j < n; ++j)
                      local_matrix(i, j) += (eps[i] * (tangent[q] * eps[j])) * w;
                else
                  for (unsigned int i = 0; i < n; ++i)
                    for (unsigned int j = 0; j < n; ++j)
                      local_matrix(i, j) += (lambda * div[i] * div[j] + 2 * mu * (eps[i] * eps[j])) * w;
              }
            if (rhs)
              {
                Stress full = increment ? trial_stress_[first + q] : stress_[first + q];
                if (gone)
                  full += (1 - release_) * removal_stress_[first + q];
                const SymmetricTensor<2, dim> sigma = in_plane<dim>(full);
                const Tensor<1, dim>          body  = weight * z.density * gravity_;
                for (unsigned int i = 0; i < n; ++i)
                  local_rhs(i) += (fe_values[u].value(i, q) * body - (internal ? eps[i] * sigma : 0.0)) * w;
              }
          }
        if (rhs)
          for (const unsigned int f : cell->face_indices())
            {
              if (!cell->face(f)->at_boundary())
                continue;
              const auto it = tractions_.find(cell->face(f)->boundary_id());
              if (it == tractions_.end())
                continue;
              fe_face.reinit(cell, f);
              for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                {
                  const Tensor<1, dim> t = it->second(fe_face.quadrature_point(q), fe_face.normal_vector(q));
                  for (unsigned int i = 0; i < n; ++i)
                    local_rhs(i) += fe_face[u].value(i, q) * t * fe_face.JxW(q);
                }
            }
        cell->get_dof_indices(indices);
        if (matrix && rhs)
          constraints.distribute_local_to_global(local_matrix, local_rhs, indices, *matrix, *rhs);
        else if (matrix)
          constraints.distribute_local_to_global(local_matrix, indices, *matrix);
        else
          constraints.distribute_local_to_global(local_rhs, indices, *rhs);
      }
    if (matrix)
      matrix->compress(VectorOperation::add);
    if (rhs)
      rhs->compress(VectorOperation::add);
    return Utilities::MPI::sum(yielding, communicator_);
  }

  template <int dim>
  void FarField<dim>::excavate(const std::function<bool(const Point<dim> &)> &inside,
                               double                                         remaining_stiffness)
  {
    if (stress_.empty())
      throw std::logic_error("far field: excavate before setup()");
    if (!(remaining_stiffness > 0) || remaining_stiffness > 1)
      throw std::invalid_argument("far field: the remaining stiffness of excavated cells must be in (0, 1]");
    if (removed_.empty())
      {
        removed_.assign(triangulation_.n_active_cells(), false);
        removal_stress_.assign(stress_.size(), Stress());
      }
    // Cells excavated earlier and fully released stay as they are.
    for (std::size_t k = 0; k < removal_stress_.size(); ++k)
      removal_stress_[k] *= (1 - release_);
    release_             = 0;
    remaining_stiffness_ = remaining_stiffness;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned() && !removed_[cell->active_cell_index()] && inside(cell->center()))
        {
          removed_[cell->active_cell_index()] = true;
          for (unsigned int q = 0; q < n_q_points_; ++q)
            {
              const std::size_t k = cell->active_cell_index() * n_q_points_ + q;
              removal_stress_[k]  = stress_[k];
              stress_[k]          = Stress();
              plastic_strain_[k]  = 0;
            }
        }
  }

  template <int dim>
  void FarField<dim>::set_release(double fraction)
  {
    if (fraction < 0 || fraction > 1)
      throw std::invalid_argument("far field: the released fraction must be in [0, 1]");
    release_ = fraction;
  }

  template <int dim>
  unsigned int FarField<dim>::n_excavated_cells() const
  {
    unsigned int n = 0;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned() && !removed_.empty() && removed_[cell->active_cell_index()])
        ++n;
    return Utilities::MPI::sum(n, communicator_);
  }

  template <int dim>
  void FarField<dim>::set_initial_stress(const StressFunction<dim> &stress)
  {
    if (stress_.empty())
      throw std::logic_error("far field: set_initial_stress before setup()");
    const QGauss<dim> quadrature(degree_ + 1);
    FEValues<dim>     fe_values(*mapping_, fe_, quadrature, update_quadrature_points);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            stress_[cell->active_cell_index() * n_q_points_ + q] = stress(fe_values.quadrature_point(q));
        }
  }

  template <int dim>
  SolveReport FarField<dim>::solve_static(double relative_tolerance, unsigned int max_iterations)
  {
    if (stress_.empty())
      throw std::logic_error("far field: solve_static before setup()");
    // The first iteration's constraints: zero where fixed, the rest of the
    // way where a displacement is prescribed; later iterations correct with
    // homogeneous ones.
    AffineConstraints<double> first;
    first.reinit(relevant_);
    DoFTools::make_hanging_node_constraints(dof_handler_, first);
    displacement_ghosted_ = displacement_;
    for (const auto &entry : prescribed_)
      {
        std::map<types::global_dof_index, double> values;
        VectorTools::interpolate_boundary_values(*mapping_, dof_handler_, entry.first,
                                                 LambdaField<dim>(entry.second.displacement), values,
                                                 ComponentMask(entry.second.mask));
        for (const auto &[dof, value] : values)
          if (!first.is_constrained(dof))
            {
              first.add_line(dof);
              first.set_inhomogeneity(dof, value - displacement_ghosted_(dof));
            }
      }
    for (const auto &[b, components] : fixed_)
      {
        std::vector<bool> mask(dim, false);
        for (unsigned int c : components)
          mask[c] = true;
        VectorTools::interpolate_boundary_values(*mapping_, dof_handler_, b,
                                                 Functions::ZeroFunction<dim>(dim), first,
                                                 ComponentMask(mask));
      }
    first.close();

    PETScWrappers::MPI::Vector rhs(owned_, communicator_), correction(owned_, communicator_),
        increment(owned_, communicator_), increment_ghosted(owned_, relevant_, communicator_);
    PETScWrappers::MPI::SparseMatrix matrix;
    {
      DynamicSparsityPattern dsp(relevant_);
      DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
      SparsityTools::distribute_sparsity_pattern(dsp, owned_, communicator_, relevant_);
      matrix.reinit(owned_, owned_, dsp, communicator_);
    }
    trial_stress_.resize(stress_.size());
    trial_plastic_strain_.resize(stress_.size());
    candidate_load_.reinit(owned_, communicator_);

    SolveReport report;
    increment_ghosted           = increment;
    report.yielding_points      = assemble_system(first, &matrix, &rhs, &increment_ghosted);
    const double first_residual = rhs.l2_norm();
    if (first_residual == 0)
      return report;
    assemble_system(constraints_, nullptr, &candidate_load_, nullptr, false);
    const double               reference = std::max(first_residual, candidate_load_.l2_norm());
    const bool                 debug     = std::getenv("DEMFEM_FEM_DEBUG") != nullptr;
    double                     residual  = first_residual;
    PETScWrappers::MPI::Vector candidate(owned_, communicator_);
    // Newton with the consistent tangent; where its steps keep needing a
    // short line search (points flipping between the face and edge returns
    // of the yield surface, as in plane-strain K0 states where the
    // out-of-plane stress equals the horizontal one), iterations go on with
    // the elastic stiffness (the initial-stiffness method: slower, but it
    // does not depend on the tangent).
    bool                                                  newton      = true;
    unsigned int                                          short_steps = 0;
    std::unique_ptr<PETScWrappers::PreconditionBoomerAMG> elastic_preconditioner;
    for (unsigned int iteration = 0;; ++iteration)
      {
        const AffineConstraints<double> &constraints = iteration == 0 ? first : constraints_;
        // Krylov tolerance: tight for the first solve, looser than the
        // remaining imbalance afterwards (inexact Newton).
        const double  krylov = iteration == 0 ? std::min(1e-3, relative_tolerance) * residual
                               : newton ? std::max(1e-3 * residual, 0.1 * relative_tolerance * reference)
                                        : std::max(1e-2 * residual, 0.1 * relative_tolerance * reference);
        SolverControl control(std::max<types::global_dof_index>(1000, dof_handler_.n_dofs()), krylov);
        // Converge on the true residual, not the preconditioned one (PETSc's
        // default for CG), so that the tolerance means out-of-balance force.
        PetscOptionsSetValue(nullptr, "-ksp_norm_type", "unpreconditioned");
        correction = 0;
        try
          {
            PETScWrappers::PreconditionBoomerAMG::AdditionalData amg;
            amg.strong_threshold = dim == 3 ? 0.5 : 0.25;
            if (!newton)
              {
                if (!elastic_preconditioner)
                  {
                    amg.symmetric_operator = true;
                    elastic_preconditioner =
                        std::make_unique<PETScWrappers::PreconditionBoomerAMG>(stiffness_, amg);
                  }
                PETScWrappers::SolverCG cg(control, communicator_);
                cg.solve(stiffness_, correction, rhs, *elastic_preconditioner);
              }
            else if (report.yielding_points == 0)
              {
                amg.symmetric_operator = true;
                PETScWrappers::PreconditionBoomerAMG preconditioner(matrix, amg);
                PETScWrappers::SolverCG              cg(control, communicator_);
                cg.solve(matrix, correction, rhs, preconditioner);
              }
            else
              {
                // A non-associated tangent is not symmetric.
                amg.symmetric_operator = false;
                PETScWrappers::PreconditionBoomerAMG       preconditioner(matrix, amg);
                PETScWrappers::SolverGMRES::AdditionalData restart(100);
                PETScWrappers::SolverGMRES                 gmres(control, communicator_, restart);
                gmres.solve(matrix, correction, rhs, preconditioner);
              }
          }
        catch (const SolverControl::NoConvergence &)
          {
            if (debug)
              std::fprintf(stderr, "  krylov failed after %u steps\n", control.last_step());
            report.converged = false;
            return report;
          }
        constraints.distribute(correction);
        report.iterations += control.last_step();
        ++report.newton_iterations;

        // Backtracking line search on the out-of-balance force (not on the
        // first correction, which carries the prescribed displacements, nor
        // on elastic-stiffness steps).
        double alpha = 1, trial_residual = 0;
        for (unsigned int search = 0;; ++search)
          {
            candidate = increment;
            candidate.add(alpha, correction);
            increment_ghosted      = candidate;
            report.yielding_points = assemble_system(constraints_, newton ? &matrix : nullptr, &rhs,
                                                     &increment_ghosted);
            trial_residual         = rhs.l2_norm();
            if (iteration == 0 || !newton ||
                (std::isfinite(trial_residual) && trial_residual < (1 - 1e-4 * alpha) * residual) ||
                search == 5)
              break;
            alpha /= 2;
          }
        increment                = candidate;
        residual                 = trial_residual;
        report.relative_residual = residual / reference;
        if (debug)
          std::fprintf(stderr, "  %s %u: residual %.3e (step %.3g), yielding %zu\n",
                       newton ? "newton" : "elastic", iteration + 1, report.relative_residual, alpha,
                       report.yielding_points);
        if (report.relative_residual <= relative_tolerance)
          break;
        short_steps = alpha < 0.25 ? short_steps + 1 : 0;
        if (newton && short_steps >= 3)
          newton = false;
        const unsigned int limit = newton ? max_iterations : 2 * max_iterations;
        if (iteration + 1 >= limit || !std::isfinite(residual))
          {
            report.converged = false;
            return report;
          }
      }

    // Accept the iterate.
    displacement_ += increment;
    displacement_ghosted_ = displacement_;
    stress_               = trial_stress_;
    for (std::size_t k = 0; k < stress_.size(); ++k)
      if (trial_plastic_strain_[k] != Stress())
        plastic_strain_[k] += std::sqrt(2.0 / 3.0 * (trial_plastic_strain_[k] * trial_plastic_strain_[k]));
    return report;
  }

  template <int dim>
  void FarField<dim>::reset_state()
  {
    displacement_         = 0;
    displacement_ghosted_ = displacement_;
    std::fill(stress_.begin(), stress_.end(), Stress());
    std::fill(plastic_strain_.begin(), plastic_strain_.end(), 0.0);
    removed_.clear();
    removal_stress_.clear();
    release_ = 0;
    dynamic_ = false;
  }

  template <int dim>
  void FarField<dim>::for_each_plastic_strain(const std::function<void(const Point<dim> &, double)> &f) const
  {
    const QGauss<dim> quadrature(degree_ + 1);
    FEValues<dim>     fe_values(*mapping_, fe_, quadrature, update_quadrature_points);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            f(fe_values.quadrature_point(q), plastic_strain_[cell->active_cell_index() * n_q_points_ + q]);
        }
  }

  // ------------------------------------------------------------------ dynamics

  template <int dim>
  void FarField<dim>::add_absorbing_boundary(const AbsorbingBoundary<dim> &boundary)
  {
    const bool from_zones = boundary.density == 0 && boundary.p_speed == 0 && boundary.s_speed == 0;
    if (!from_zones && (!(boundary.density > 0) || !(boundary.p_speed > 0) || !(boundary.s_speed > 0)))
      throw std::invalid_argument(
          "far field: an absorbing boundary needs density and wave speeds > 0 (or all 0: "
          "those of the zones along it)");
    absorbing_.push_back(boundary);
  }

  template <int dim>
  void FarField<dim>::add_free_field(types::boundary_id b, double density, double p_speed, double s_speed,
                                     std::shared_ptr<FarField<dim>> column)
  {
    if (!column)
      throw std::invalid_argument("far field: a free-field boundary needs its column");
    if (Utilities::MPI::n_mpi_processes(column->communicator()) != 1)
      throw std::invalid_argument("far field: a free-field column runs on one rank (MPI_COMM_SELF)");
    add_absorbing_boundary({b, density, p_speed, s_speed, {}});
    free_fields_.push_back({b, density, p_speed, s_speed, std::move(column), {}});
  }

  template <int dim>
  bool FarField<dim>::probe_if_owned(const Point<dim> &p, ProbedPoint &out) const
  {
    const auto hit = GridTools::find_active_cell_around_point(*mapping_, dof_handler_, p);
    if (hit.first.state() != IteratorState::valid || !hit.first->is_locally_owned())
      return false;
    const Quadrature<dim>            q(GeometryInfo<dim>::project_to_unit_cell(hit.second));
    FEValues<dim>                    fe_values(*mapping_, fe_, q, update_values | update_gradients);
    const FEValuesExtractors::Vector u(0);
    fe_values.reinit(hit.first);
    out = ProbedPoint();
    out.dofs.resize(fe_.n_dofs_per_cell());
    hit.first->get_dof_indices(out.dofs);
    for (unsigned int i = 0; i < fe_.n_dofs_per_cell(); ++i)
      {
        out.values.push_back(fe_values[u].value(i, 0));
        out.strains.push_back(fe_values[u].symmetric_gradient(i, 0));
      }
    out.zone = &zone(hit.first->material_id());
    return true;
  }

  template <int dim>
  typename FarField<dim>::ProbedPoint FarField<dim>::probe(const Point<dim> &p) const
  {
    ProbedPoint out;
    if (!probe_if_owned(p, out))
      throw std::invalid_argument(
          "far field: the free-field column does not reach the depth of a point of its side");
    return out;
  }

  template <int dim>
  typename FarField<dim>::PointMonitor FarField<dim>::monitor(const std::vector<Point<dim>> &points) const
  {
    const unsigned int rank = Utilities::MPI::this_mpi_process(communicator_);
    const unsigned int none = Utilities::MPI::n_mpi_processes(communicator_);
    PointMonitor       m;
    m.points = points;
    m.probes.resize(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      {
        const bool         found = probe_if_owned(points[k], m.probes[k]);
        const unsigned int owner = Utilities::MPI::min(found ? rank : none, communicator_);
        if (owner == none)
          {
            std::ostringstream s;
            s << "far field: the point (" << points[k] << ") is outside the mesh";
            throw std::invalid_argument(s.str());
          }
        m.here.push_back(owner == rank);
      }
    return m;
  }

  template <int dim>
  std::vector<Tensor<1, dim>> FarField<dim>::velocities(const PointMonitor &m) const
  {
    std::vector<double> flat(m.points.size() * dim, 0.0);
    if (dynamic_)
      {
        velocity_ghosted_ = velocity_;
        for (std::size_t k = 0; k < m.points.size(); ++k)
          if (m.here[k])
            {
              const ProbedPoint &pt = m.probes[k];
              for (std::size_t i = 0; i < pt.dofs.size(); ++i)
                for (unsigned int d = 0; d < dim; ++d)
                  flat[k * dim + d] += static_cast<double>(velocity_ghosted_(pt.dofs[i])) * pt.values[i][d];
            }
        Utilities::MPI::sum(flat, communicator_, flat);
      }
    std::vector<Tensor<1, dim>> v(m.points.size());
    for (std::size_t k = 0; k < m.points.size(); ++k)
      for (unsigned int d = 0; d < dim; ++d)
        v[k][d] = flat[k * dim + d];
    return v;
  }

  template <int dim>
  void FarField<dim>::add_free_field_loads(PETScWrappers::MPI::Vector &force)
  {
    const QGaussLobatto<dim - 1>         face_nodal(degree_ + 1);
    FEFaceValues<dim>                    fe_face(*mapping_, fe_, face_nodal,
                                                 update_values | update_quadrature_points | update_normal_vectors |
                                                     update_JxW_values);
    const unsigned int                   n = fe_.n_dofs_per_cell();
    Vector<double>                       local(n);
    std::vector<types::global_dof_index> indices(n);
    const FEValuesExtractors::Vector     u(0);
    for (auto &ff : free_fields_)
      {
        const bool                  first_time = ff.points.empty();
        std::size_t                 k          = 0;
        PETScWrappers::MPI::Vector &cv         = ff.column->velocity_ghosted_;
        cv                                     = ff.column->velocity_;
        PETScWrappers::MPI::Vector cu(ff.column->owned_, ff.column->relevant_, ff.column->communicator_);
        cu = ff.column->dynamic_u_;
        for_each_boundary_face(dof_handler_, ff.boundary, [&](const auto &cell, const unsigned int f) {
          fe_face.reinit(cell, f);
          local                                  = 0;
          const auto [density, p_speed, s_speed] = medium_beyond(ff.density, ff.p_speed, ff.s_speed,
                                                                 zone(cell->material_id()));
          for (unsigned int q = 0; q < face_nodal.size(); ++q, ++k)
            {
              if (first_time)
                {
                  // The column point at the same depth (the column's
                  // first coordinates at its middle).
                  const Point<dim> x = fe_face.quadrature_point(q);
                  Point<dim>       c = ff.column->triangulation().begin_active()->center();
                  c[dim - 1]         = x[dim - 1];
                  ff.points.push_back(ff.column->probe(c));
                }
              const ProbedPoint      &pt = ff.points[k];
              Tensor<1, dim>          v;
              SymmetricTensor<2, dim> e;
              for (std::size_t i = 0; i < pt.dofs.size(); ++i)
                {
                  v += static_cast<double>(cv(pt.dofs[i])) * pt.values[i];
                  e += static_cast<double>(cu(pt.dofs[i])) * pt.strains[i];
                }
              const Stress         s  = pt.zone->elastic_stress(embed<dim>(e));
              const Tensor<1, dim> n_ = fe_face.normal_vector(q);
              const double         vn = v * n_;
              Tensor<1, dim>       t;
              for (unsigned int i = 0; i < dim; ++i)
                for (unsigned int j = 0; j < dim; ++j)
                  t[i] += s[i][j] * n_[j];
              t += density * (p_speed * vn * n_ + s_speed * (v - vn * n_));
              for (unsigned int i = 0; i < n; ++i)
                local(i) += fe_face[u].value(i, q) * t * fe_face.JxW(q);
            }
          cell->get_dof_indices(indices);
          force.add(indices, local);
        });
      }
    force.compress(VectorOperation::add);
  }

  template <int dim>
  void FarField<dim>::set_rayleigh_damping(double alpha, double beta)
  {
    if (alpha < 0 || beta < 0)
      throw std::invalid_argument("far field: Rayleigh damping coefficients must be >= 0");
    rayleigh_alpha_ = alpha;
    rayleigh_beta_  = beta;
    factors_dt_     = -1; // (in dynamics: the update factors again at the next step)
  }

  template <int dim>
  void FarField<dim>::start_dynamics()
  {
    if (stress_.empty())
      throw std::logic_error("far field: start_dynamics before setup()");
    const unsigned int                   n = fe_.n_dofs_per_cell();
    std::vector<types::global_dof_index> indices(n);
    const FEValuesExtractors::Vector     u(0);

    // Lumped mass: Gauss-Lobatto points are the element's nodes, so the
    // mass matrix integrated with them is diagonal (and positive).
    mass_.reinit(owned_, communicator_);
    PETScWrappers::MPI::Vector row_abs(owned_, communicator_);
    {
      const QGaussLobatto<dim> nodal(degree_ + 1);
      const QGauss<dim>        quadrature(degree_ + 1);
      const UpdateFlags        at_points = share_ ? update_quadrature_points : update_default;
      FEValues<dim>            fe_mass(*mapping_, fe_, nodal, update_values | update_JxW_values | at_points);
      FEValues<dim>  fe_stiff(*mapping_, fe_, quadrature, update_gradients | update_JxW_values | at_points);
      Vector<double> local_mass(n), local_abs(n);
      FullMatrix<double> k(n, n);
      for (const auto &cell : dof_handler_.active_cell_iterators())
        {
          if (!cell->is_locally_owned())
            continue;
          fe_mass.reinit(cell);
          fe_stiff.reinit(cell);
          const Zone &z = zone(cell->material_id());
          local_mass    = 0;
          for (unsigned int q = 0; q < nodal.size(); ++q)
            {
              // At the node as seen from this cell (a share may jump across a
              // cell face: at the edge of an overlap band).
              const Point<dim> &x     = fe_mass.quadrature_point(q);
              const double      share = share_ ? share_at(x + 1e-9 * (cell->center() - x)) : 1.0;
              for (unsigned int i = 0; i < n; ++i)
                local_mass(i) += share * z.density * fe_mass[u].value(i, q).norm_square() * fe_mass.JxW(q);
            }
          // Row sums of |K_e| bound those of |K| (Gershgorin on M^-1 K).
          k = 0;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const double share = share_ ? share_at(fe_stiff.quadrature_point(q)) : 1.0;
              for (unsigned int i = 0; i < n; ++i)
                for (unsigned int j = 0; j < n; ++j)
                  {
                    const auto ei = fe_stiff[u].symmetric_gradient(i, q);
                    const auto ej = fe_stiff[u].symmetric_gradient(j, q);
                    k(i, j) += share *
                               (z.lame_lambda() * trace(ei) * trace(ej) + 2 * z.shear_modulus() * (ei * ej)) *
                               fe_stiff.JxW(q);
                  }
            }
          local_abs = 0;
          for (unsigned int i = 0; i < n; ++i)
            for (unsigned int j = 0; j < n; ++j)
              local_abs(i) += std::abs(k(i, j));
          cell->get_dof_indices(indices);
          mass_.add(indices, local_mass);
          row_abs.add(indices, local_abs);
        }
      mass_.compress(VectorOperation::add);
      row_abs.compress(VectorOperation::add);
    }
    {
      PETScWrappers::MPI::Vector ratio(owned_, communicator_);
      pointwise_divide(ratio, row_abs, mass_);
      constraints_.set_zero(ratio);
      omega_max_ = std::sqrt(ratio.linfty_norm());
    }

    // Dashpots and input loads, lumped at the nodes of the faces.
    dashpot_diagonal_.reinit(owned_, communicator_);
    has_off_diagonal_ = false;
    {
      DynamicSparsityPattern dsp(relevant_);
      DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
      SparsityTools::distribute_sparsity_pattern(dsp, owned_, communicator_, relevant_);
      dashpot_off_diagonal_.reinit(owned_, owned_, dsp, communicator_);
    }
    input_loads_.clear();
    input_loads_.resize(absorbing_.size());
    const QGaussLobatto<dim - 1>    face_nodal(degree_ + 1);
    FEFaceValues<dim>               fe_face(*mapping_, fe_, face_nodal,
                                            update_values | update_normal_vectors | update_JxW_values);
    FullMatrix<double>              local(n, n);
    Vector<double>                  local_diag(n);
    std::array<Vector<double>, dim> local_input;
    for (auto &v : local_input)
      v.reinit(n);
    double largest_off = 0, largest_diag = 0;
    for (std::size_t a = 0; a < absorbing_.size(); ++a)
      {
        const AbsorbingBoundary<dim> &ab = absorbing_[a];
        for (unsigned int d = 0; d < dim; ++d)
          input_loads_[a][d].reinit(owned_, communicator_);
        for_each_boundary_face(dof_handler_, ab.boundary, [&](const auto &cell, const unsigned int f) {
          fe_face.reinit(cell, f);
          local = 0;
          for (auto &v : local_input)
            v = 0;
          const auto [density, p_speed, s_speed] = medium_beyond(ab.density, ab.p_speed, ab.s_speed,
                                                                 zone(cell->material_id()));
          for (unsigned int q = 0; q < face_nodal.size(); ++q)
            {
              const Tensor<1, dim> normal = fe_face.normal_vector(q);
              const double         w      = fe_face.JxW(q) * density;
              for (unsigned int i = 0; i < n; ++i)
                {
                  const Tensor<1, dim> phi_i = fe_face[u].value(i, q);
                  if (phi_i.norm_square() == 0)
                    continue;
                  const double ni = phi_i * normal;
                  for (unsigned int j = 0; j < n; ++j)
                    {
                      const Tensor<1, dim> phi_j = fe_face[u].value(j, q);
                      const double         nj    = phi_j * normal;
                      local(i, j) += w * (p_speed * ni * nj + s_speed * (phi_i * phi_j - ni * nj));
                    }
                  for (unsigned int d = 0; d < dim; ++d)
                    local_input[d](i) += 2 * w *
                                         (p_speed * normal[d] * ni + s_speed * (phi_i[d] - normal[d] * ni));
                }
            }
          cell->get_dof_indices(indices);
          for (unsigned int i = 0; i < n; ++i)
            {
              local_diag(i) = local(i, i);
              largest_diag  = std::max(largest_diag, std::abs(local(i, i)));
              local(i, i)   = 0;
              for (unsigned int j = 0; j < n; ++j)
                largest_off = std::max(largest_off, std::abs(local(i, j)));
            }
          dashpot_diagonal_.add(indices, local_diag);
          constraints_.distribute_local_to_global(local, indices, dashpot_off_diagonal_);
          if (ab.incident_velocity)
            for (unsigned int d = 0; d < dim; ++d)
              input_loads_[a][d].add(indices, local_input[d]);
        });
        for (unsigned int d = 0; d < dim; ++d)
          input_loads_[a][d].compress(VectorOperation::add);
      }
    dashpot_diagonal_.compress(VectorOperation::add);
    dashpot_off_diagonal_.compress(VectorOperation::add);
    largest_off       = Utilities::MPI::max(largest_off, communicator_);
    largest_diag      = Utilities::MPI::max(largest_diag, communicator_);
    has_off_diagonal_ = largest_off > 1e-12 * largest_diag;

    dynamic_u_.reinit(owned_, communicator_);
    velocity_.reinit(owned_, communicator_);
    velocity_ghosted_.reinit(owned_, relevant_, communicator_);
    keep_factor_.reinit(owned_, communicator_);
    force_factor_.reinit(owned_, communicator_);
    factors_dt_ = -1;
    time_       = 0;
    dynamic_    = true;
  }

  template <int dim>
  double FarField<dim>::stable_time_step(double safety) const
  {
    if (!dynamic_)
      throw std::logic_error("far field: stable_time_step before start_dynamics()");
    // Central difference with stiffness-proportional damping beta K: the
    // highest mode has damping ratio xi = beta omega / 2 and is stable for
    // dt <= 2 / omega (sqrt(1 + xi^2) - xi) (Belytschko et al., Nonlinear
    // Finite Elements for Continua and Structures, 2000, section 6.2).
    const double xi = rayleigh_beta_ * omega_max_ / 2;
    return safety * 2 / omega_max_ * (std::sqrt(1 + xi * xi) - xi);
  }

  template <int dim>
  void FarField<dim>::set_dynamic_state(const std::function<Tensor<1, dim>(const Point<dim> &)> &displacement,
                                        const std::function<Tensor<1, dim>(const Point<dim> &)> &velocity)
  {
    if (!dynamic_)
      throw std::logic_error("far field: set_dynamic_state before start_dynamics()");
    VectorTools::interpolate(*mapping_, dof_handler_, LambdaField<dim>(displacement), dynamic_u_);
    VectorTools::interpolate(*mapping_, dof_handler_, LambdaField<dim>(velocity), velocity_);
    constraints_.set_zero(dynamic_u_);
    constraints_.set_zero(velocity_);
  }

  template <int dim>
  void FarField<dim>::advance(double dt)
  {
    if (!dynamic_)
      throw std::logic_error("far field: advance before start_dynamics()");
    // The implicit part (lumped mass, mass-proportional damping, dashpot
    // diagonal) is diagonal: (M + dt/2 D) v+ = (M - dt/2 D) v- + dt f.
    if (dt != factors_dt_)
      {
        PETScWrappers::MPI::Vector d(owned_, communicator_), plus(owned_, communicator_),
            minus(owned_, communicator_), dt_vec(owned_, communicator_);
        d = dashpot_diagonal_;
        d.add(rayleigh_alpha_, mass_);
        plus = mass_;
        plus.add(dt / 2, d);
        minus = mass_;
        minus.add(-dt / 2, d);
        pointwise_divide(keep_factor_, minus, plus);
        dt_vec = dt;
        pointwise_divide(force_factor_, dt_vec, plus);
        factors_dt_ = dt;
      }

    PETScWrappers::MPI::Vector force(owned_, communicator_), tmp(owned_, communicator_);
    for (std::size_t a = 0; a < absorbing_.size(); ++a)
      if (absorbing_[a].incident_velocity)
        {
          const Tensor<1, dim> v = absorbing_[a].incident_velocity(time_);
          for (unsigned int d = 0; d < dim; ++d)
            if (v[d] != 0)
              force.add(v[d], input_loads_[a][d]);
        }
    if (!free_fields_.empty())
      add_free_field_loads(force);
    stiffness_.vmult(tmp, dynamic_u_);
    force -= tmp;
    if (rayleigh_beta_ > 0)
      {
        stiffness_.vmult(tmp, velocity_);
        force.add(-rayleigh_beta_, tmp);
      }
    if (has_off_diagonal_)
      {
        dashpot_off_diagonal_.vmult(tmp, velocity_);
        force -= tmp;
      }
    force.scale(force_factor_);
    velocity_.scale(keep_factor_);
    velocity_ += force;
    constraints_.set_zero(velocity_);
    dynamic_u_.add(dt, velocity_);
    displacement_.add(dt, velocity_);
    displacement_ghosted_ = displacement_;
    time_ += dt;
    // Each column once, even where it serves both sides.
    std::vector<FarField<dim> *> columns;
    for (auto &ff : free_fields_)
      if (std::find(columns.begin(), columns.end(), ff.column.get()) == columns.end())
        columns.push_back(ff.column.get());
    for (FarField<dim> *column : columns)
      column->advance(dt);
  }

  template <int dim>
  double FarField<dim>::share_at(const Point<dim> &x) const
  {
    if (!share_)
      return 1;
    const double s = share_(x);
    if (!(s > 0) || !(s <= 1))
      {
        std::ostringstream m;
        m << "far field: the share of mass and stiffness at (" << x << ") is " << s
          << "; it must lie in (0, 1]";
        throw std::invalid_argument(m.str());
      }
    return s;
  }

  template <int dim>
  const PETScWrappers::MPI::Vector &FarField<dim>::free_part(const PETScWrappers::MPI::Vector &delta,
                                                             const char                       *what) const
  {
    if (!dynamic_)
      throw std::logic_error(std::string("far field: ") + what + " before start_dynamics()");
    if (change_.size() != delta.size())
      change_.reinit(owned_, communicator_);
    change_ = delta;
    constraints_.set_zero(change_);
    return change_;
  }

  template <int dim>
  void FarField<dim>::move_by(const double factor, const PETScWrappers::MPI::Vector &change)
  {
    dynamic_u_.add(factor, change);
    displacement_.add(factor, change);
    displacement_ghosted_ = displacement_;
  }

  template <int dim>
  void FarField<dim>::correct_displacement(const PETScWrappers::MPI::Vector &delta)
  {
    move_by(1, free_part(delta, "correct_displacement"));
  }

  template <int dim>
  void FarField<dim>::correct_velocity(const PETScWrappers::MPI::Vector &delta)
  {
    velocity_ += free_part(delta, "correct_velocity");
  }

  template <int dim>
  void FarField<dim>::correct_velocity(const PETScWrappers::MPI::Vector &delta, const double drift_time)
  {
    const PETScWrappers::MPI::Vector &change = free_part(delta, "correct_velocity");
    velocity_ += change;
    move_by(drift_time, change);
  }

  template <int dim>
  double FarField<dim>::kinetic_energy() const
  {
    if (!dynamic_)
      return 0;
    PETScWrappers::MPI::Vector mv(owned_, communicator_);
    mv = velocity_;
    mv.scale(mass_);
    return 0.5 * (mv * velocity_);
  }

  template <int dim>
  double FarField<dim>::strain_energy() const
  {
    if (!dynamic_)
      return 0;
    PETScWrappers::MPI::Vector ku(owned_, communicator_);
    stiffness_.vmult(ku, dynamic_u_);
    return 0.5 * (ku * dynamic_u_);
  }

  // ---------------------------------------------------------------- evaluation

  template <int dim>
  Tensor<1, dim> FarField<dim>::evaluate_at(const PETScWrappers::MPI::Vector &ghosted,
                                            const Point<dim>                 &p) const
  {
    Tensor<1, dim> value;
    int            found = 0;
    const auto     hit   = GridTools::find_active_cell_around_point(*mapping_, dof_handler_, p);
    if (hit.first.state() == IteratorState::valid && hit.first->is_locally_owned())
      {
        const Quadrature<dim>            q(GeometryInfo<dim>::project_to_unit_cell(hit.second));
        FEValues<dim>                    fe_values(*mapping_, fe_, q, update_values);
        std::vector<Tensor<1, dim>>      values(1);
        const FEValuesExtractors::Vector u(0);
        fe_values.reinit(hit.first);
        fe_values[u].get_function_values(ghosted, values);
        value = values[0];
        found = 1;
      }
    found = Utilities::MPI::sum(found, communicator_);
    if (found == 0)
      {
        std::ostringstream s;
        s << "far field: the point (" << p << ") is outside the mesh";
        throw std::invalid_argument(s.str());
      }
    return Utilities::MPI::sum(value, communicator_) / found;
  }

  template <int dim>
  Tensor<1, dim> FarField<dim>::displacement_at(const Point<dim> &p) const
  {
    displacement_ghosted_ = displacement_;
    return evaluate_at(displacement_ghosted_, p);
  }

  template <int dim>
  Tensor<1, dim> FarField<dim>::velocity_at(const Point<dim> &p) const
  {
    if (!dynamic_)
      return Tensor<1, dim>();
    velocity_ghosted_ = velocity_;
    return evaluate_at(velocity_ghosted_, p);
  }

  template <int dim>
  void FarField<dim>::for_each_quadrature_point(
      const std::function<void(const Point<dim> &, const Stress &, double)> &f) const
  {
    const QGauss<dim> quadrature(degree_ + 1);
    FEValues<dim>     fe_values(*mapping_, fe_, quadrature, update_quadrature_points | update_JxW_values);
    for (const auto &cell : dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const std::size_t k = cell->active_cell_index() * n_q_points_ + q;
              if (!removed_.empty() && removed_[cell->active_cell_index()])
                f(fe_values.quadrature_point(q), stress_[k] + (1 - release_) * removal_stress_[k],
                  fe_values.JxW(q));
              else
                f(fe_values.quadrature_point(q), stress_[k], fe_values.JxW(q));
            }
        }
  }

  template <int dim>
  void FarField<dim>::for_each_boundary_vertex(
      types::boundary_id b, const std::function<void(const Point<dim> &, const Tensor<1, dim> &)> &f) const
  {
    displacement_ghosted_ = displacement_;
    std::set<unsigned int> seen;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        for (const unsigned int face : cell->face_indices())
          {
            const auto fc = cell->face(face);
            if (!fc->at_boundary() || fc->boundary_id() != b)
              continue;
            for (unsigned int v = 0; v < fc->n_vertices(); ++v)
              {
                if (!seen.insert(fc->vertex_index(v)).second)
                  continue;
                Tensor<1, dim> value;
                for (unsigned int d = 0; d < dim; ++d)
                  value[d] = displacement_ghosted_(fc->vertex_dof_index(v, d));
                f(fc->vertex(v), value);
              }
          }
      }
  }

  template <int dim>
  std::string FarField<dim>::write_fields(const std::string &directory, const std::string &stem,
                                          unsigned int counter) const
  {
    displacement_ghosted_ = displacement_;
    DataOut<dim> out;
    out.attach_dof_handler(dof_handler_);
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> vector(
        dim, DataComponentInterpretation::component_is_part_of_vector);
    out.add_data_vector(displacement_ghosted_, std::vector<std::string>(dim, "displacement"),
                        DataOut<dim>::type_dof_data, vector);
    if (dynamic_)
      {
        velocity_ghosted_ = velocity_;
        out.add_data_vector(velocity_ghosted_, std::vector<std::string>(dim, "velocity"),
                            DataOut<dim>::type_dof_data, vector);
      }
    // Cell averages of the stress (tension positive) and its invariants.
    const unsigned int         n_cells     = triangulation_.n_active_cells();
    const char                *names[3][3] = {{"stress_xx", "stress_xy", "stress_xz"},
                                              {"", "stress_yy", "stress_yz"},
                                              {"", "", "stress_zz"}};
    std::vector<Vector<float>> components(6, Vector<float>(n_cells));
    Vector<float>      mean(n_cells), deviatoric(n_cells), zone_id(n_cells), rank(n_cells), plastic(n_cells);
    const QGauss<dim>  quadrature(degree_ + 1);
    FEValues<dim>      fe_values(*mapping_, fe_, quadrature, update_JxW_values);
    const unsigned int index[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        if (!cell->is_locally_owned())
          continue;
        fe_values.reinit(cell);
        Stress average;
        double volume = 0, plastic_average = 0;
        for (unsigned int q = 0; q < quadrature.size(); ++q)
          {
            average += fe_values.JxW(q) * stress_[cell->active_cell_index() * n_q_points_ + q];
            plastic_average += fe_values.JxW(q) *
                               plastic_strain_[cell->active_cell_index() * n_q_points_ + q];
            volume += fe_values.JxW(q);
          }
        average /= volume;
        const unsigned int c = cell->active_cell_index();
        plastic[c]           = plastic_average / volume;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = i; j < 3; ++j)
            components[index[i][j]][c] = average[i][j];
        mean[c]       = trace(average) / 3;
        deviatoric[c] = std::sqrt(1.5) * deviator(average).norm();
        zone_id[c]    = cell->material_id();
        rank[c]       = triangulation_.locally_owned_subdomain();
      }
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = i; j < 3; ++j)
        out.add_data_vector(components[index[i][j]], names[i][j], DataOut<dim>::type_cell_data);
    out.add_data_vector(mean, "mean_stress", DataOut<dim>::type_cell_data);
    out.add_data_vector(deviatoric, "deviatoric_stress_q", DataOut<dim>::type_cell_data);
    out.add_data_vector(plastic, "plastic_strain", DataOut<dim>::type_cell_data);
    out.add_data_vector(zone_id, "zone", DataOut<dim>::type_cell_data);
    out.add_data_vector(rank, "rank", DataOut<dim>::type_cell_data);
    out.build_patches(*mapping_, degree_, DataOut<dim>::curved_inner_cells);
    return out.write_vtu_with_pvtu_record(directory + "/", stem, counter, communicator_, 4);
  }

  template class FarField<2>;
  template class FarField<3>;
} // namespace fem
