#include <dem/io/particle_vtu.h>
#include <studies/common/coupled_output.h>
#include <studies/far_field/far_field_common.h>

#include <deal.II/base/mpi.h>

#include <cstdio>
#include <filesystem>

namespace studies::coupled
{
  template <int dim>
  CoupledOutput<dim>::CoupledOutput(std::string directory, const dem::Simulation<dim> &dem, std::string stem)
      : directory_(std::move(directory)), stem_(std::move(stem)), reference_(dem.particles.position)
  {
    if (far_field::root())
      std::filesystem::create_directories(directory_);
    MPI_Barrier(MPI_COMM_WORLD);
  }

  template <int dim>
  void CoupledOutput<dim>::write(const fem::FarField<dim> &field, const dem::Simulation<dim> &dem,
                                 const double time)
  {
    const auto        counter = static_cast<unsigned int>(steps_.size());
    const std::string fields  = field.write_fields(directory_, "fields", counter);
    char              name[32];
    std::snprintf(name, sizeof name, "particles_%04u.vtu", counter);
    if (far_field::root())
      dem::io::write_particle_vtu(directory_ + "/" + name, dem.particles, reference_);
    steps_.push_back({time, {fields, name}});
    far_field::write_pvd_parts(pvd_path(), steps_);
  }

  template class CoupledOutput<2>;
  template class CoupledOutput<3>;
} // namespace studies::coupled
