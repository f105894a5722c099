#include <dem/io/particle_vtu.h>
#include <studies/common/coupled_output.h>
#include <studies/far_field/far_field_common.h>

#include <deal.II/base/mpi.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>

namespace studies::coupled
{
  namespace
  {
    /// Run f() on rank 0 of `communicator`; what it throws is thrown on every rank.
    template <typename F>
    void on_root(const MPI_Comm communicator, const bool root, F f)
    {
      std::string error;
      if (root)
        try
          {
            f();
          }
        catch (const std::exception &e)
          {
            error = e.what();
            if (error.empty())
              error = "coupled output: failed";
          }
      error = dealii::Utilities::MPI::broadcast(communicator, error, 0);
      if (!error.empty())
        throw std::runtime_error(error);
    }
  } // namespace

  template <int dim>
  CoupledOutput<dim>::CoupledOutput(std::string directory, const fem::FarField<dim> &field,
                                    const dem::Simulation<dim> &dem, std::string stem)
      : directory_(std::move(directory)), stem_(std::move(stem)), communicator_(field.communicator()),
        root_(dealii::Utilities::MPI::this_mpi_process(communicator_) == 0),
        reference_(dem.particles.position)
  {
    on_root(communicator_, root_, [&] { std::filesystem::create_directories(directory_); });
  }

  template <int dim>
  void CoupledOutput<dim>::write(const fem::FarField<dim> &field, const dem::Simulation<dim> &dem,
                                 const double time)
  {
    const auto        counter = static_cast<unsigned int>(steps_.size());
    const std::string fields  = field.write_fields(directory_, "fields", counter);
    char              name[32];
    std::snprintf(name, sizeof name, "particles_%04u.vtu", counter);
    steps_.push_back({time, {fields, name}});
    on_root(communicator_, root_, [&] {
      dem::io::write_particle_vtu(directory_ + "/" + name, dem.particles, reference_);
      far_field::write_pvd_parts(pvd_path(), steps_);
    });
  }

  template <int dim>
  std::unique_ptr<CoupledOutput<dim>>
  CoupledOutput<dim>::every(const double interval, const std::string &directory,
                            const fem::FarField<dim> &field, const dem::Simulation<dim> &dem)
  {
    if (!(interval > 0) || directory.empty())
      return nullptr;
    auto out       = std::make_unique<CoupledOutput<dim>>(directory, field, dem);
    out->interval_ = interval;
    out->next_     = interval;
    out->write(field, dem, 0);
    return out;
  }

  template <int dim>
  void CoupledOutput<dim>::write_if_due(const fem::FarField<dim> &field, const dem::Simulation<dim> &dem,
                                        const double time, const double dt)
  {
    if (interval_ > 0 && time >= next_ - 0.5 * dt)
      {
        write(field, dem, time);
        next_ += interval_;
      }
  }

  void print_warnings(const coupling::BandReport &report, const MPI_Comm communicator, const std::string &who)
  {
    if (dealii::Utilities::MPI::this_mpi_process(communicator) == 0)
      for (const std::string &w : report.warnings)
        std::cerr << who << ": warning: " << w << "\n";
  }

  template class CoupledOutput<2>;
  template class CoupledOutput<3>;
} // namespace studies::coupled
