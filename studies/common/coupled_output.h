// What the coupled studies share around a coupled model: ParaView output of
// both sides in one time series (the far field's fields, .pvtu, and the
// particles, .vtu, as the two parts of one .pvd), and the setup's warnings.
#pragma once

#include <coupling/overlap_coupler.h>
#include <dem/simulation.h>
#include <fem/far_field.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace studies::coupled
{
  template <int dim>
  class CoupledOutput
  {
  public:
    /// Into `directory` (made if missing) on the far field's ranks:
    /// fields_NNNN.pvtu with its pieces, particles_NNNN.vtu and `<stem>.pvd`;
    /// the particles' displacements from their positions in `dem` now.
    CoupledOutput(std::string directory, const fem::FarField<dim> &field, const dem::Simulation<dim> &dem,
                  std::string stem = "coupled");
    /// Write both sides at `time` [s] and rewrite the .pvd (all the far
    /// field's ranks call it; the particles and the .pvd are its rank 0's,
    /// and a failure there is thrown on every rank).
    void write(const fem::FarField<dim> &field, const dem::Simulation<dim> &dem, double time);
    /// With an `interval` [s]: the output of a run that begins now (its
    /// first snapshot at t = 0 written), or none for an interval of 0 or no
    /// directory; write_if_due() then writes the others.
    static std::unique_ptr<CoupledOutput> every(double interval, const std::string &directory,
                                                const fem::FarField<dim>   &field,
                                                const dem::Simulation<dim> &dem);
    /// Write both sides if a snapshot of the interval is due at `time`, the
    /// end of a step of `dt` (within dt / 2 of it).
    void write_if_due(const fem::FarField<dim> &field, const dem::Simulation<dim> &dem, double time,
                      double dt);

  private:
    std::string                   pvd_path() const { return directory_ + "/" + stem_ + ".pvd"; }
    std::string                   directory_, stem_;
    MPI_Comm                      communicator_;
    bool                          root_;
    std::vector<dem::Vector<dim>> reference_;
    std::vector<std::pair<double, std::vector<std::string>>> steps_;
    double                                                   interval_ = 0, next_ = 0;
  };

  /// Print the setup's warnings on `communicator`'s rank 0 as `who: warning: ...`.
  void print_warnings(const coupling::BandReport &report, MPI_Comm communicator, const std::string &who);
} // namespace studies::coupled
