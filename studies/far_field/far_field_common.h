// What the far-field studies share: MPI start-up, zones and output folders
// from the deck, ParaView collections, CSV parts gathered from the ranks.
#pragma once

#include <fem/time_series.h>
#include <fem/zone.h>
#include <studies/deck/deck.h>

#include <chrono>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace studies::far_field
{
  inline constexpr double max_double = std::numeric_limits<double>::max();

  /// MPI (and PETSc) for the far field: started once per process, by
  /// mpiexec or alone, and closed at exit.
  void ensure_mpi();
  /// Rank 0 of MPI_COMM_WORLD (the one that writes files).
  bool root();

  /// Entries of a material zone in `subsection name` (defaults as given).
  void      declare_zone(Deck &deck, const std::string &name, const std::string &e, const std::string &nu,
                         const std::string &density, const std::string &model, const std::string &c,
                         const std::string &phi, const std::string &psi);
  fem::Zone read_zone(Deck &deck, const std::string &name);

  /// `output directory` (results/<study>) and `plots`.
  void declare_output(Deck &deck, const std::string &study);
  /// The output folder (with plots/), made by rank 0 before the others go on.
  std::string output_folder(Deck &deck);

  /// A .pvd file listing the field files (ParaView opens it).
  void write_pvd(const std::string &out, const std::vector<std::pair<double, std::string>> &files);
  /// The .pvd file `path` (written by the rank that calls it) of a time
  /// series of several parts: per time the files of each part, in order.
  void write_pvd_parts(const std::string                                              &path,
                       const std::vector<std::pair<double, std::vector<std::string>>> &steps);

  /// Rows of a CSV file written by every rank: on rank 0 the header (its own
  /// text) followed by all ranks' rows in rank order; empty elsewhere.
  std::string gather_rows(const std::string &header, const std::string &rows);

  /// Seismic input: `input motion` (a Gaussian pulse or a CSV record of
  /// velocity or acceleration), `pulse width`, `input file`, `input
  /// quantity`, `input is` (outcrop or incident).
  void declare_input_motion(Deck &deck);
  /// `rock shear wave speed` and `rock density` of the elastic rock under the
  /// ground (the compliant base).
  void declare_rock(Deck &deck, const std::string &shear_wave_speed);
  struct InputMotion
  {
    fem::TimeSeries velocity;  ///< of the record [m/s] (an acceleration record integrated)
    double          scale = 1; ///< incident wave / record: 1/2 for an outcrop record
    double          incident(double t) const { return scale * velocity(t); }
    /// |F[response](f) / F[incident](f)| by direct Fourier sums over the samples.
    double amplification(const std::vector<double> &times, const std::vector<double> &response,
                         double f) const;
  };
  InputMotion read_input_motion(Deck &deck);
  /// |F[response](f) / F[incident](f)| by direct Fourier sums over the samples.
  double amplification(const std::vector<double> &times, const std::vector<double> &response,
                       const std::function<double(double)> &incident, double f);

  double seconds_since(std::chrono::steady_clock::time_point start);
} // namespace studies::far_field
