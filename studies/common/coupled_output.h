// ParaView output of a coupled model: both sides in one time series, the far
// field's fields (.pvtu) and the particles (.vtu) as the two parts of one .pvd.
#pragma once

#include <dem/simulation.h>
#include <fem/far_field.h>

#include <string>
#include <utility>
#include <vector>

namespace studies::coupled
{
  template <int dim>
  class CoupledOutput
  {
  public:
    /// Into `directory` (made if missing): fields_NNNN.pvtu with its pieces,
    /// particles_NNNN.vtu and `<stem>.pvd`; the particles' displacements from
    /// their positions in `dem` now.
    CoupledOutput(std::string directory, const dem::Simulation<dim> &dem, std::string stem = "coupled");
    /// Write both sides at `time` [s] and rewrite the .pvd (all ranks call it).
    void               write(const fem::FarField<dim> &field, const dem::Simulation<dim> &dem, double time);
    std::size_t        n_snapshots() const { return steps_.size(); }
    const std::string &directory() const { return directory_; }
    std::string        pvd_path() const { return directory_ + "/" + stem_ + ".pvd"; }

  private:
    std::string                                              directory_, stem_;
    std::vector<dem::Vector<dim>>                            reference_;
    std::vector<std::pair<double, std::vector<std::string>>> steps_;
  };
} // namespace studies::coupled
