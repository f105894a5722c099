#include <coupling/overlap_coupler.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_precondition.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_pattern.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

namespace coupling
{
  using namespace dealii;

  namespace
  {
    /// Throw the first rank's message on every rank, where any rank has one.
    void throw_if_any(const MPI_Comm communicator, const std::string &message)
    {
      for (const std::string &m : Utilities::MPI::all_gather(communicator, message))
        if (!m.empty())
          throw std::invalid_argument(m);
    }

    /// A sequential PETSc vector's entries from `values`.
    void set_values(PETScWrappers::MPI::Vector &v, const std::vector<double> &values)
    {
      for (std::size_t i = 0; i < values.size(); ++i)
        v(i) = values[i];
      v.compress(VectorOperation::insert);
    }

    /// Each value as rank 0 has it, on every rank.
    template <typename... T>
    void broadcast_from_root(const MPI_Comm communicator, T &...values)
    {
      ((values = Utilities::MPI::broadcast(communicator, values, 0)), ...);
    }

    template <int dim>
    std::string point_text(const Point<dim> &p)
    {
      std::ostringstream s;
      s << "(" << p << ")";
      return s.str();
    }
  } // namespace

  template <int dim>
  OverlapCoupler<dim>::OverlapCoupler(OverlapBand<dim> band, CouplerSettings settings)
      : band_(std::move(band)), settings_(settings)
  {
    if (!(settings_.regularisation >= 0) || !(settings_.tolerance > 0) || !(settings_.min_band_elements >= 0))
      throw std::invalid_argument(
          "overlap coupler: regularisation >= 0, tolerance > 0 and min_band_elements >= 0");
  }

  template <int dim>
  OverlapCoupler<dim>::~OverlapCoupler() = default;

  template <int dim>
  const BandReport &OverlapCoupler<dim>::setup(const fem::FarField<dim>      &field,
                                               const std::vector<Point<dim>> &positions,
                                               const std::vector<double>     &masses)
  {
    communicator_                           = field.communicator();
    root_                                   = Utilities::MPI::this_mpi_process(communicator_) == 0;
    report_                                 = BandReport();
    const FiniteElement<dim> &fe            = field.dof_handler().get_fe();
    const unsigned int        n             = fe.n_dofs_per_cell();
    const unsigned int        min_particles = settings_.min_particles_per_cell > 0
                                                  ? settings_.min_particles_per_cell
                                                  : 4 * fe.base_element(0).n_dofs_per_cell();

    // The band cells of this rank and the largest element size of all.
    std::map<CellId, std::size_t> band_cells; // locally owned -> particles in it
    double                        element_size = 0, fe_mass = 0;
    for (const auto &cell : field.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned() && band_.in_band(cell->center()))
        {
          band_cells[cell->id()] = 0;
          element_size += cell->measure();
          fe_mass += field.zone(cell->material_id()).density * cell->measure();
        }
    const double band_volume = Utilities::MPI::sum(element_size, communicator_);
    report_.fe_density       = Utilities::MPI::sum(fe_mass, communicator_) / band_volume;
    report_.n_cells          = Utilities::MPI::sum(band_cells.size(), communicator_);
    report_.element_size     = std::pow(band_volume / std::max<std::size_t>(report_.n_cells, 1), 1.0 / dim);
    if (report_.n_cells == 0)
      throw std::invalid_argument(
          "overlap coupler: no cell of the far field has its centre in the overlap band "
          "(is the DEM region inside the mesh, and the band wider than the elements?)");
    if (band_.width() < settings_.min_band_elements * report_.element_size * (1 - 1e-9))
      {
        std::ostringstream s;
        s << "overlap coupler: the band (width " << band_.width() << " m) is "
          << band_.width() / report_.element_size << " elements of " << report_.element_size
          << " m wide; at least " << settings_.min_band_elements << " are needed";
        throw std::invalid_argument(s.str());
      }

    // Rank 0 checks the particles and sends those near the band to all.
    std::string         message;
    std::vector<double> candidates; // index, x, y(, z)
    if (root_)
      {
        if (masses.size() != positions.size())
          throw std::invalid_argument("overlap coupler: one mass per particle position expected");
        particle_weights_.assign(positions.size(), 0);
        for (std::size_t p = 0; p < positions.size(); ++p)
          {
            if (message.empty() && !band_.region().contains(positions[p]))
              message = "overlap coupler: particle " + std::to_string(p) + " at " + point_text(positions[p]) +
                        " lies outside the DEM region";
            particle_weights_[p] = band_.dem_weight(positions[p]);
            report_.dem_mass += masses[p];
            report_.weighted_dem_mass += particle_weights_[p] * masses[p];
            const double depth = band_.region().depth(positions[p]);
            if (depth < band_.width() + 2 * report_.element_size)
              {
                candidates.push_back(p);
                for (unsigned int d = 0; d < dim; ++d)
                  candidates.push_back(positions[p][d]);
              }
          }
      }
    throw_if_any(communicator_, message);
    candidates = Utilities::MPI::broadcast(communicator_, candidates, 0);

    // Each candidate goes to the band cell with the smallest id among those
    // that contain it, on the rank that owns that cell: the same choice for
    // any number of ranks.
    const GridTools::Cache<dim> cache(field.triangulation(), field.mapping());
    struct Located
    {
      std::size_t particle;
      Point<dim>  unit;
    };
    std::map<CellId, std::vector<Located>>            located;
    std::vector<unsigned int>                         seen(candidates.size() / (dim + 1), 0);
    typename Triangulation<dim>::active_cell_iterator hint;
    for (std::size_t k = 0; k < seen.size(); ++k)
      {
        Point<dim> x;
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = candidates[k * (dim + 1) + 1 + d];
        const auto first = GridTools::find_active_cell_around_point(cache, x, hint);
        if (first.first == field.triangulation().end())
          continue;
        hint        = first.first;
        seen[k]     = 1;
        auto   hits = GridTools::find_all_active_cells_around_point(field.mapping(), field.triangulation(), x,
                                                                    1e-10, first);
        bool   found = false;
        CellId best;
        Point<dim>                                        best_unit;
        typename Triangulation<dim>::active_cell_iterator best_cell;
        for (const auto &[cell, unit] : hits)
          if (band_.in_band(cell->center()) && (!found || cell->id() < best))
            {
              found     = true;
              best      = cell->id();
              best_unit = unit;
              best_cell = cell;
            }
        if (found && best_cell->is_locally_owned())
          located[best].push_back({static_cast<std::size_t>(candidates[k * (dim + 1)]), best_unit});
      }
    Utilities::MPI::max(seen, communicator_, seen);
    message.clear();
    for (std::size_t k = 0; k < seen.size() && message.empty(); ++k)
      if (!seen[k])
        {
          Point<dim> x;
          for (unsigned int d = 0; d < dim; ++d)
            x[d] = candidates[k * (dim + 1) + 1 + d];
          message = "overlap coupler: particle " +
                    std::to_string(static_cast<std::size_t>(candidates[k * (dim + 1)])) + " at " +
                    point_text(x) + " near the band lies outside the far field's mesh";
        }
    throw_if_any(communicator_, message);

    // Particles per band cell.
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    message.clear();
    for (auto &[id, count] : band_cells)
      {
        const auto it = located.find(id);
        count         = it == located.end() ? 0 : it->second.size();
        if (count < fewest)
          {
            fewest = count;
            if (count < min_particles)
              {
                const auto         cell = field.triangulation().create_cell_iterator(id);
                std::ostringstream s;
                s << "overlap coupler: the band cell at " << point_text(cell->center()) << " holds " << count
                  << " particles; the projection needs at least " << min_particles
                  << " per cell (finer particles, coarser elements, or band / min particles per cell)";
                message = s.str();
              }
          }
      }
    report_.fewest_particles_per_cell = Utilities::MPI::min(fewest, communicator_);
    throw_if_any(communicator_, message);

    // Shape values per particle, sent to rank 0: per cell the DoFs, fixed
    // flags, support points, then per particle its index and shape values.
    std::vector<types::global_dof_index> ints;
    std::vector<double>                  reals;
    std::vector<types::global_dof_index> dofs(n);
    const std::vector<Point<dim>>       &unit_support = fe.get_unit_support_points();
    message.clear();
    for (const auto &[id, list] : located)
      {
        const auto tria_cell = field.triangulation().create_cell_iterator(id);
        const typename DoFHandler<dim>::active_cell_iterator cell(&field.triangulation(), tria_cell->level(),
                                                                  tria_cell->index(), &field.dof_handler());
        cell->get_dof_indices(dofs);
        ints.push_back(list.size());
        for (unsigned int i = 0; i < n; ++i)
          {
            ints.push_back(dofs[i]);
            const auto *entries = field.constraints().get_constraint_entries(dofs[i]);
            if (entries != nullptr && !entries->empty() && message.empty())
              message = "overlap coupler: the band cell at " + point_text(cell->center()) +
                        " has a hanging node; refine the band uniformly";
            ints.push_back(field.constraints().is_constrained(dofs[i]) ? 1 : 0);
            const Point<dim> s = field.mapping().transform_unit_to_real_cell(cell, unit_support[i]);
            for (unsigned int d = 0; d < dim; ++d)
              reals.push_back(s[d]);
          }
        std::vector<Point<dim>> units;
        for (const Located &l : list)
          units.push_back(l.unit);
        const Quadrature<dim> q(units);
        FEValues<dim>         fe_values(field.mapping(), fe, q, update_values);
        fe_values.reinit(cell);
        for (std::size_t k = 0; k < list.size(); ++k)
          {
            ints.push_back(list[k].particle);
            for (unsigned int i = 0; i < n; ++i)
              reals.push_back(fe_values.shape_value(i, k));
          }
      }
    throw_if_any(communicator_, message);
    const auto all_ints  = Utilities::MPI::gather(communicator_, ints, 0);
    const auto all_reals = Utilities::MPI::gather(communicator_, reals, 0);

    std::vector<types::global_dof_index> band_dofs;
    if (root_)
      {
        // Particle records in particle order, whatever rank sent them.
        struct Record
        {
          std::size_t                    particle;
          const types::global_dof_index *dofs;   // n pairs (dof, fixed)
          const double                  *points; // n support points
          const double                  *values; // n shape values
          std::uint32_t                  cell;   // the band cell, numbered as received
        };
        std::vector<Record> records;
        std::uint32_t       n_cells = 0;
        for (std::size_t r = 0; r < all_ints.size(); ++r)
          {
            std::size_t i = 0, x = 0;
            while (i < all_ints[r].size())
              {
                const std::size_t count     = all_ints[r][i++];
                const auto       *cell_dofs = &all_ints[r][i];
                i += 2 * n;
                const double *points = &all_reals[r][x];
                x += n * dim;
                for (std::size_t k = 0; k < count; ++k)
                  {
                    records.push_back({static_cast<std::size_t>(all_ints[r][i]), cell_dofs, points,
                                       &all_reals[r][x], n_cells});
                    ++i;
                    x += n;
                  }
                ++n_cells;
              }
          }
        std::sort(records.begin(), records.end(),
                  [](const Record &a, const Record &b) { return a.particle < b.particle; });

        std::map<types::global_dof_index, std::uint32_t> index;
        band_particles_.clear();
        band_particle_mass_.clear();
        band_particle_cell_.clear();
        band_reference_.clear();
        n_located_cells_ = n_cells;
        entry_start_.assign(1, 0);
        entries_.clear();
        band_dof_points_.clear();
        band_dof_components_.clear();
        fixed_.clear();
        for (const Record &rec : records)
          {
            report_.dem_density += masses[rec.particle]; // (over the volume below)
            band_particles_.push_back(rec.particle);
            band_particle_mass_.push_back(particle_weights_[rec.particle] * masses[rec.particle]);
            band_particle_cell_.push_back(rec.cell);
            band_reference_.push_back(positions[rec.particle]);
            for (unsigned int i = 0; i < n; ++i)
              {
                const auto [it, added] = index.emplace(rec.dofs[2 * i], band_dofs.size());
                if (added)
                  {
                    band_dofs.push_back(rec.dofs[2 * i]);
                    fixed_.push_back(rec.dofs[2 * i + 1] != 0);
                    Point<dim> s;
                    for (unsigned int d = 0; d < dim; ++d)
                      s[d] = rec.points[i * dim + d];
                    band_dof_points_.push_back(s);
                    band_dof_components_.push_back(fe.system_to_component_index(i).first);
                  }
                if (rec.values[i] != 0)
                  entries_.push_back({it->second, rec.values[i]});
              }
            entry_start_.push_back(entries_.size());
          }

        // M = N^T W N (entries of one particle couple DoFs of one component).
        const std::size_t      n_band = band_dofs.size();
        DynamicSparsityPattern dsp(n_band, n_band);
        for (std::size_t k = 0; k + 1 < entry_start_.size(); ++k)
          for (std::uint32_t a = entry_start_[k]; a < entry_start_[k + 1]; ++a)
            for (std::uint32_t b = entry_start_[k]; b < entry_start_[k + 1]; ++b)
              if (band_dof_components_[entries_[a].dof] == band_dof_components_[entries_[b].dof])
                dsp.add(entries_[a].dof, entries_[b].dof);
        SparsityPattern pattern;
        pattern.copy_from(dsp);
        projection_ = std::make_unique<PETScWrappers::SparseMatrix>();
        projection_->reinit(pattern);
        projection_diagonal_.assign(n_band, 0);
        for (std::size_t k = 0; k + 1 < entry_start_.size(); ++k)
          {
            const double w = band_particle_mass_[k];
            for (std::uint32_t a = entry_start_[k]; a < entry_start_[k + 1]; ++a)
              for (std::uint32_t b = entry_start_[k]; b < entry_start_[k + 1]; ++b)
                if (band_dof_components_[entries_[a].dof] == band_dof_components_[entries_[b].dof])
                  {
                    const double m = w * entries_[a].value * entries_[b].value;
                    projection_->add(entries_[a].dof, entries_[b].dof, m);
                    if (a == b)
                      projection_diagonal_[entries_[a].dof] += m;
                  }
          }
        for (std::size_t i = 0; i < n_band; ++i)
          projection_->add(i, i, settings_.regularisation * projection_diagonal_[i]);
        projection_->compress(VectorOperation::add);
        projection_jacobi_ = std::make_unique<PETScWrappers::PreconditionJacobi>(*projection_);
        projection_solver_ = Solver();
        work_in_.reinit(MPI_COMM_SELF, n_band, n_band);
        work_out_.reinit(MPI_COMM_SELF, n_band, n_band);
        constraint_.reset();
        constraint_masses_.clear();
        report_.n_particles  = band_particles_.size();
        report_.n_fixed_dofs = std::count(fixed_.begin(), fixed_.end(), true);
      }

    report_.dem_density = Utilities::MPI::broadcast(communicator_, report_.dem_density, 0) / band_volume;
    if (std::abs(report_.dem_density - report_.fe_density) > settings_.density_tolerance * report_.fe_density)
      {
        std::ostringstream s;
        s << "the band's DEM density " << report_.dem_density
          << " kg/m^3 (particle mass over the band cells' "
          << "volume) differs from the far field's " << report_.fe_density << " kg/m^3 there by more than "
          << 100 * settings_.density_tolerance << " %: waves reflect at the band";
        report_.warnings.push_back(s.str());
      }

    // All ranks: the band DoFs and the ones owned here.
    band_dofs_ = Utilities::MPI::broadcast(communicator_, band_dofs, 0);
    std::vector<char> fixed(fixed_.begin(), fixed_.end());
    fixed = Utilities::MPI::broadcast(communicator_, fixed, 0);
    fixed_.assign(fixed.begin(), fixed.end());
    correction_.reinit(field.locally_owned_dofs(), field.communicator());
    owned_band_.clear();
    const IndexSet &owned = field.locally_owned_dofs();
    for (std::size_t k = 0; k < band_dofs_.size(); ++k)
      if (owned.is_element(band_dofs_[k]))
        owned_band_.push_back(k);
    report_.n_dofs = band_dofs_.size();
    last_correction_.assign(band_dofs_.size(), 0.0);
    masses_of_ = nullptr;

    // The band block of the stiffness: each rank its owned rows, all ranks all.
    {
      std::map<types::global_dof_index, std::uint32_t> index;
      for (std::size_t k = 0; k < band_dofs_.size(); ++k)
        index.emplace(band_dofs_[k], k);
      const auto         &stiffness = field.stiffness_matrix();
      std::vector<double> triplets; // row, column, value (band indices: exact in a double)
      for (const std::uint32_t k : owned_band_)
        for (auto e = stiffness.begin(band_dofs_[k]); e != stiffness.end(band_dofs_[k]); ++e)
          {
            const auto column = index.find(e->column());
            if (column != index.end() && e->value() != 0)
              triplets.insert(triplets.end(), {double(k), double(column->second), e->value()});
          }
      std::vector<std::vector<Entry>> rows(band_dofs_.size());
      for (const auto &part : Utilities::MPI::all_gather(communicator_, triplets))
        for (std::size_t t = 0; t + 2 < part.size(); t += 3)
          rows[std::size_t(part[t])].push_back({std::uint32_t(part[t + 1]), part[t + 2]});
      stiffness_start_.assign(1, 0);
      stiffness_entries_.clear();
      for (const auto &row : rows)
        {
          stiffness_entries_.insert(stiffness_entries_.end(), row.begin(), row.end());
          stiffness_start_.push_back(stiffness_entries_.size());
        }
    }
    broadcast_from_root(communicator_, report_.n_particles, report_.n_fixed_dofs, report_.dem_mass,
                        report_.weighted_dem_mass);
    return report_;
  }

  template <int dim>
  std::vector<double> OverlapCoupler<dim>::band_values(const PETScWrappers::MPI::Vector &v) const
  {
    // One rank owns each entry and the others add zeros: the sum is exact.
    std::vector<double> out(band_dofs_.size(), 0.0);
    for (const std::uint32_t k : owned_band_)
      out[k] = v(band_dofs_[k]);
    Utilities::MPI::sum(out, communicator_, out);
    return out;
  }

  template <int dim>
  void OverlapCoupler<dim>::add_to(const std::vector<double> &values, PETScWrappers::MPI::Vector &v) const
  {
    add_owned(Utilities::MPI::broadcast(communicator_, values, 0), v);
  }

  template <int dim>
  void OverlapCoupler<dim>::add_owned(const std::vector<double> &all, PETScWrappers::MPI::Vector &v) const
  {
    if (all.size() != band_dofs_.size())
      throw std::logic_error("overlap coupler: add_to needs one value per band DoF");
    for (const std::uint32_t k : owned_band_)
      v(band_dofs_[k]) += all[k];
    v.compress(VectorOperation::add);
  }

  template <int dim>
  void OverlapCoupler<dim>::band_stiffness_times(const std::vector<double> &x, std::vector<double> &y) const
  {
    if (x.size() != band_dofs_.size() || stiffness_start_.size() != band_dofs_.size() + 1)
      throw std::logic_error(
          "overlap coupler: band_stiffness_times needs setup() and one value per band DoF");
    y.assign(x.size(), 0.0);
    for (std::size_t i = 0; i < x.size(); ++i)
      for (std::uint32_t e = stiffness_start_[i]; e < stiffness_start_[i + 1]; ++e)
        y[i] += stiffness_entries_[e].value * x[stiffness_entries_[e].dof];
  }

  template <int dim>
  unsigned int OverlapCoupler<dim>::solve(const PETScWrappers::SparseMatrix       &matrix,
                                          const PETScWrappers::PreconditionJacobi &jacobi, Solver &solver,
                                          const std::vector<double> &rhs, std::vector<double> &x) const
  {
    const std::size_t n_band = rhs.size();
    double            norm   = 0;
    for (const double r : rhs)
      norm += r * r;
    x.assign(n_band, 0.0);
    if (norm == 0)
      return 0;
    set_values(work_in_, rhs);
    work_out_ = 0; // the initial guess
    // One solver per matrix, kept between solves (PETSc keeps its set-up).
    if (!solver.cg)
      {
        solver.control = std::make_unique<SolverControl>(10 * n_band + 100, 0.0);
        solver.cg      = std::make_unique<PETScWrappers::SolverCG>(*solver.control, MPI_COMM_SELF);
      }
    solver.control->set_tolerance(settings_.tolerance * std::sqrt(norm));
    solver.cg->solve(matrix, work_out_, work_in_, jacobi);
    for (std::size_t i = 0; i < n_band; ++i)
      x[i] = work_out_(i);
    return solver.control->last_step();
  }

  template <int dim>
  std::vector<double> OverlapCoupler<dim>::project(const std::vector<Vector> &particle_values) const
  {
    if (!projection_)
      throw std::logic_error("overlap coupler: project before setup() (or not on rank 0)");
    std::vector<double> projected;
    solve(*projection_, *projection_jacobi_, projection_solver_, weighted_sum(particle_values), projected);
    return projected;
  }

  template <int dim>
  std::vector<double> OverlapCoupler<dim>::weighted_sum(const std::vector<Vector> &particle_values) const
  {
    std::vector<double> sum(band_dofs_.size(), 0.0);
    for (std::size_t k = 0; k < band_particles_.size(); ++k)
      {
        const Vector &v = particle_values.at(band_particles_[k]);
        const double  w = band_particle_mass_[k];
        for (std::uint32_t a = entry_start_[k]; a < entry_start_[k + 1]; ++a)
          sum[entries_[a].dof] += w * entries_[a].value * v[band_dof_components_[entries_[a].dof]];
      }
    return sum;
  }

  template <int dim>
  std::vector<double> OverlapCoupler<dim>::projection_times(const std::vector<double> &x) const
  {
    set_values(work_in_, x);
    projection_->vmult(work_out_, work_in_);
    std::vector<double> y(x.size());
    for (std::size_t i = 0; i < y.size(); ++i)
      y[i] = work_out_(i);
    return y;
  }

  template <int dim>
  double OverlapCoupler<dim>::mismatch(const std::vector<double> &fe_values,
                                       const std::vector<Vector> &particle_values) const
  {
    const std::vector<double> projected = project(particle_values);
    double                    largest   = 0;
    for (std::size_t i = 0; i < projected.size(); ++i)
      if (!fixed_[i])
        largest = std::max(largest, std::abs(fe_values.at(i) - projected[i]));
    return largest;
  }

  template <int dim>
  void OverlapCoupler<dim>::build_constraint_matrix(const std::vector<double> &fe_masses) const
  {
    // K = M + eps diag(M) + M_F on the free DoFs; a prescribed DoF's row and
    // column are eliminated (its multiplier field is known) and its diagonal
    // kept at that of M for the conditioning.
    const std::size_t      n_band = band_dofs_.size();
    DynamicSparsityPattern dsp(n_band, n_band);
    for (std::size_t i = 0; i < n_band; ++i)
      {
        dsp.add(i, i);
        if (fixed_[i])
          continue;
        for (auto it = projection_->begin(i); it != projection_->end(i); ++it)
          if (!fixed_[it->column()])
            dsp.add(i, it->column());
      }
    SparsityPattern pattern;
    pattern.copy_from(dsp);
    constraint_ = std::make_unique<PETScWrappers::SparseMatrix>();
    constraint_->reinit(pattern);
    for (std::size_t i = 0; i < n_band; ++i)
      {
        if (fixed_[i])
          {
            constraint_->add(i, i, (*projection_)(i, i));
            continue;
          }
        for (auto it = projection_->begin(i); it != projection_->end(i); ++it)
          if (!fixed_[it->column()])
            constraint_->add(i, it->column(), it->value());
        if (!(fe_masses[i] > 0))
          throw std::logic_error(
              "overlap coupler: a free band DoF has no far-field mass (start_dynamics first?)");
        constraint_->add(i, i, fe_masses[i]);
      }
    constraint_->compress(VectorOperation::add);
    constraint_jacobi_ = std::make_unique<PETScWrappers::PreconditionJacobi>(*constraint_);
    constraint_solver_ = Solver(); // (a new matrix and preconditioner)
    constraint_masses_ = fe_masses;
  }

  template <int dim>
  ConstraintReport OverlapCoupler<dim>::constrain(std::vector<double>       &fe_values,
                                                  const std::vector<double> &fe_masses,
                                                  std::vector<Vector>       &particle_values) const
  {
    if (!projection_)
      throw std::logic_error("overlap coupler: constrain before setup() (or not on rank 0)");
    const std::size_t n_band = band_dofs_.size();
    if (fe_values.size() != n_band || fe_masses.size() != n_band)
      throw std::logic_error("overlap coupler: one FE value and mass per band DoF expected");
    if (!constraint_ || constraint_masses_ != fe_masses)
      build_constraint_matrix(fe_masses);

    ConstraintReport    report;
    std::vector<double> rhs = weighted_sum(particle_values), projected, s(n_band), z;
    report.iterations += solve(*projection_, *projection_jacobi_, projection_solver_, rhs, projected);

    // (M_r + M_F) z = M_F (V_hat - V) on the free DoFs, z = V_hat - V at
    // prescribed ones (an infinite FE mass); docs/adr/0008.
    std::vector<double> fixed_part(n_band, 0.0);
    bool                any_fixed = false;
    for (std::size_t i = 0; i < n_band; ++i)
      {
        s[i] = projected[i] - fe_values[i];
        if (fixed_[i])
          {
            fixed_part[i] = s[i];
            any_fixed     = any_fixed || s[i] != 0;
          }
        else
          report.mismatch = std::max(report.mismatch, std::abs(s[i]));
      }
    for (std::size_t i = 0; i < n_band; ++i)
      rhs[i] = fixed_[i] ? (*projection_)(i, i) * s[i] : fe_masses[i] * s[i];
    if (any_fixed)
      {
        const std::vector<double> mf = projection_times(fixed_part);
        for (std::size_t i = 0; i < n_band; ++i)
          if (!fixed_[i])
            rhs[i] -= mf[i];
      }
    report.iterations += solve(*constraint_, *constraint_jacobi_, constraint_solver_, rhs, z);

    // FE: V += M_F^-1 M z (the unregularised M keeps momentum exactly).
    std::vector<double> mz = projection_times(z);
    for (std::size_t i = 0; i < n_band; ++i)
      mz[i] -= settings_.regularisation * projection_diagonal_[i] * z[i];
    for (std::size_t i = 0; i < n_band; ++i)
      {
        report.largest_multiplier = std::max(report.largest_multiplier, std::abs(z[i]));
        if (fixed_[i])
          continue;
        const double dv = mz[i] / fe_masses[i];
        report.fe_energy_change += fe_masses[i] * (fe_values[i] * dv + 0.5 * dv * dv);
        fe_values[i] += dv;
      }
    // DEM: v_p -= N(X_p) z.
    for (std::size_t k = 0; k < band_particles_.size(); ++k)
      {
        Vector dv;
        for (std::uint32_t a = entry_start_[k]; a < entry_start_[k + 1]; ++a)
          dv[band_dof_components_[entries_[a].dof]] -= entries_[a].value * z[entries_[a].dof];
        Vector &v = particle_values[band_particles_[k]];
        report.dem_energy_change += band_particle_mass_[k] * (v * dv + 0.5 * dv * dv);
        v += dv;
      }
    report.dissipated_energy = -(report.fe_energy_change + report.dem_energy_change);
    return report;
  }

  template <int dim>
  ConstraintReport OverlapCoupler<dim>::constrain_field(fem::FarField<dim> &field, const bool velocities,
                                                        std::vector<Vector> &particle_values,
                                                        const double         drift_time) const
  {
    std::vector<double> values = band_values(velocities ? field.velocity() : field.dynamic_displacement());
    // The lumped mass does not change in dynamics: gathered once per field.
    if (masses_of_ != &field)
      {
        band_masses_ = band_values(field.lumped_mass());
        masses_of_   = &field;
      }
    const std::vector<double> &masses = band_masses_;
    ConstraintReport           report;
    std::vector<double>        change(band_dofs_.size(), 0.0);
    if (root_)
      {
        const std::vector<double> before = values;
        report                           = constrain(values, masses, particle_values);
        for (std::size_t i = 0; i < change.size(); ++i)
          change[i] = values[i] - before[i];
      }
    PETScWrappers::MPI::Vector &delta = correction_;
    delta                             = 0;
    last_correction_                  = Utilities::MPI::broadcast(communicator_, change, 0);
    add_owned(last_correction_, delta);
    if (velocities && drift_time != 0)
      field.correct_velocity(delta, drift_time);
    else if (velocities)
      field.correct_velocity(delta);
    else
      field.correct_displacement(delta);
    broadcast_from_root(communicator_, report.dissipated_energy, report.fe_energy_change,
                        report.dem_energy_change, report.mismatch, report.largest_multiplier,
                        report.iterations);
    return report;
  }

  template <int dim>
  ConstraintReport OverlapCoupler<dim>::constrain_velocities(fem::FarField<dim>  &field,
                                                             std::vector<Vector> &particle_velocities,
                                                             const double         drift_time) const
  {
    return constrain_field(field, true, particle_velocities, drift_time);
  }

  template <int dim>
  ConstraintReport
  OverlapCoupler<dim>::constrain_displacements(fem::FarField<dim>  &field,
                                               std::vector<Vector> &particle_displacements) const
  {
    ConstraintReport report  = constrain_field(field, false, particle_displacements, 0);
    report.dissipated_energy = report.fe_energy_change = report.dem_energy_change = 0; // (velocities only)
    return report;
  }

  template <int dim>
  NonAffinity<dim> OverlapCoupler<dim>::non_affinity(const std::vector<Vector> &particle_displacements,
                                                     const double               reference_deformation) const
  {
    if (!projection_)
      throw std::logic_error("overlap coupler: non_affinity before setup() (or not on rank 0)");
    // Per band cell the weighted least-squares affine fit u = a + B (X - X_c)
    // of its particles' displacements: sums of the normal equations.
    constexpr unsigned int             m = dim + 1;
    std::vector<FullMatrix<double>>    normal(n_located_cells_, FullMatrix<double>(m, m));
    std::vector<std::array<Vector, m>> rhs(n_located_cells_);
    std::vector<Point<dim>>            centre(n_located_cells_);
    std::vector<double>                weight(n_located_cells_, 0.0);
    for (std::size_t k = 0; k < band_particles_.size(); ++k)
      {
        const std::uint32_t c = band_particle_cell_[k];
        centre[c] += band_particle_mass_[k] * band_reference_[k];
        weight[c] += band_particle_mass_[k];
      }
    for (std::uint32_t c = 0; c < n_located_cells_; ++c)
      centre[c] /= weight[c];
    const auto basis = [&](const std::size_t k) {
      std::array<double, m> phi;
      phi[0] = 1;
      for (unsigned int d = 0; d < dim; ++d)
        phi[1 + d] = band_reference_[k][d] - centre[band_particle_cell_[k]][d];
      return phi;
    };
    for (std::size_t k = 0; k < band_particles_.size(); ++k)
      {
        const std::uint32_t c   = band_particle_cell_[k];
        const auto          phi = basis(k);
        const Vector       &u   = particle_displacements.at(band_particles_[k]);
        for (unsigned int a = 0; a < m; ++a)
          {
            for (unsigned int b = 0; b < m; ++b)
              normal[c](a, b) += band_particle_mass_[k] * phi[a] * phi[b];
            rhs[c][a] += band_particle_mass_[k] * phi[a] * u;
          }
      }
    std::vector<std::array<Vector, m>> fit(n_located_cells_);
    for (std::uint32_t c = 0; c < n_located_cells_; ++c)
      {
        FullMatrix<double> inverse(m, m);
        inverse.invert(normal[c]);
        for (unsigned int a = 0; a < m; ++a)
          for (unsigned int b = 0; b < m; ++b)
            fit[c][a] += inverse(a, b) * rhs[c][b];
      }
    // Residual and affine part, RMS over each cell.
    std::vector<double> residual(n_located_cells_, 0.0), affine(n_located_cells_, 0.0);
    for (std::size_t k = 0; k < band_particles_.size(); ++k)
      {
        const std::uint32_t c   = band_particle_cell_[k];
        const auto          phi = basis(k);
        Vector              deformation;
        for (unsigned int d = 0; d < dim; ++d)
          deformation += phi[1 + d] * fit[c][1 + d];
        const Vector misfit = particle_displacements[band_particles_[k]] - fit[c][0] - deformation;
        residual[c] += band_particle_mass_[k] * misfit.norm_square();
        affine[c] += band_particle_mass_[k] * deformation.norm_square();
      }
    // Each cell's residual against the larger of its own deformation, a
    // tenth of the band's largest, and the deformation of the strain floor
    // over an element: cells that hardly deform (ahead of a wave, a
    // translation) cannot trip the monitor with round-off over round-off.
    double largest_deformation = 0;
    for (std::uint32_t c = 0; c < n_located_cells_; ++c)
      largest_deformation = std::max(largest_deformation, std::sqrt(affine[c] / weight[c]));
    const double     floor = std::max({0.1 * std::max(largest_deformation, reference_deformation),
                                       settings_.non_affinity_strain_floor * report_.element_size,
                                       std::numeric_limits<double>::min()});
    NonAffinity<dim> out;
    out.largest_deformation = largest_deformation;
    for (std::uint32_t c = 0; c < n_located_cells_; ++c)
      {
        const double r = std::sqrt(residual[c] / weight[c]), s = std::sqrt(affine[c] / weight[c]);
        const double fraction = r / std::max(s, floor);
        if (fraction > out.largest || c == 0)
          {
            out.largest     = fraction;
            out.where       = centre[c];
            out.residual    = r;
            out.deformation = s;
          }
      }
    return out;
  }

  template class OverlapCoupler<2>;
  template class OverlapCoupler<3>;
} // namespace coupling
