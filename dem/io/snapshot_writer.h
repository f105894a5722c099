// Particle snapshots: one HDF5 file per output time plus an XDMF index that
// ParaView opens as a time series.
//
// Layout of `<directory>/<basename>_<6-digit index>.h5` (N particles):
//   position  N x 3 float64 [m]      (z = 0 in 2D)
//   radius    N     float64 [m]
//   velocity  N x 3 float64 [m/s]    (z = 0 in 2D)
//   spin      N x 3 float64 [rad/s]  ((0, 0, w) in 2D)
//   force     N x 3 float64 [N]      (z = 0 in 2D; per metre of thickness in 2D)
//   id        N     uint64
//   material  N     int32
//   connectivity N  int64            (0..N-1: the Polyvertex topology for XDMF)
//   clump     N     int64            (the clump of a pebble, -1 for a free particle)
// and the root attributes `time` (float64, s), `step` (uint64), `dimension`
// (int32, 2 or 3).
//
// `<directory>/<basename>.xdmf` is rewritten after every snapshot. It is a
// temporal collection of Uniform grids with Polyvertex topology; the heavy data
// are referenced by file name only, so the directory can be moved. The `id`
// data item is declared as Int64 (what every XDMF reader understands); HDF5
// converts the stored uint64 values on reading, exactly for ids below 2^63.
#pragma once

#include <dem/core/particle_store.h>

// dimension.h calls Vector<3>::cross, which Eigen defines in <Eigen/Geometry>.
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace dem::io
{
  /**
   * Writes one HDF5 snapshot per call to write() and keeps the XDMF time-series
   * index of all snapshots written by this object up to date.
   *
   * Every file is written under a temporary name and renamed when complete, so
   * an interrupted run never leaves a truncated snapshot or index. Numbering
   * starts at 0 for every new writer: a writer created on a directory that holds
   * an earlier series overwrites it.
   */
  template <int dim>
  class SnapshotWriter
  {
  public:
    /// Write into `directory` (created if missing), with files named
    /// `<basename>_000000.h5`, ... and `<basename>.xdmf`.
    SnapshotWriter(const std::string &directory, const std::string &basename = "particles");

    /// Write the snapshot of `p` at simulation time `time` [s] and step `step`,
    /// then rewrite the XDMF index. A snapshot at the time of the previous one
    /// replaces it. Throws std::runtime_error naming the file
    /// and the operation if anything fails (the previous files stay valid).
    void write(const ParticleStore<dim> &p, double time, std::uint64_t step);

    /// Number of snapshots written so far.
    std::size_t n_snapshots() const { return entries.size(); }

    /// Path of the XDMF index file.
    std::string xdmf_path() const;

    /// Path of the HDF5 file of snapshot `index` (0-based; need not exist yet).
    std::string snapshot_path(std::size_t index) const;

    /// What the XDMF index needs to know about one snapshot.
    struct Entry
    {
      std::string   file_name;
      double        time;
      std::uint64_t step;
      std::size_t   n_particles;
    };

    /// The snapshots written so far, and a writer that continues a series
    /// (after a restart) from the index of an earlier writer of it.
    const std::vector<Entry> &index() const { return entries; }
    void                      resume(std::vector<Entry> earlier) { entries = std::move(earlier); }

  private:
    /// The XDMF text for all entries.
    std::string xdmf_text() const;

    std::string        directory;
    std::string        basename;
    std::vector<Entry> entries;
  };

  /// Touching contacts as segments between the centres of the two bodies
  /// (force chains); for a wall contact the second end is the contact point.
  template <int dim>
  struct ContactChains
  {
    std::vector<Vector<dim>> from, to;
    /// Force on the first body [N] and its normal component's magnitude [N].
    std::vector<Vector<dim>> force;
    std::vector<double>      normal_force;

    std::size_t size() const { return from.size(); }
  };

  /**
   * Writes contact-force snapshots: one HDF5 file per call, `<basename>_NNNNNN.h5`
   * with the segment end points, the force vector and the normal force of every
   * touching contact, and an XDMF time series (`<basename>.xdmf`) in which each
   * contact is a line cell, so ParaView draws the force chains (colour or tube
   * radius by `normal force`). Files are written atomically.
   */
  template <int dim>
  class ContactSnapshotWriter
  {
  public:
    ContactSnapshotWriter(const std::string &directory, const std::string &basename = "contacts");

    void write(const ContactChains<dim> &c, double time, std::uint64_t step);

    std::size_t n_snapshots() const { return entries.size(); }

    struct Entry
    {
      std::string file_name;
      double      time;
      std::size_t n_contacts;
    };

    /// As SnapshotWriter::index() and resume().
    const std::vector<Entry> &index() const { return entries; }
    void                      resume(std::vector<Entry> earlier) { entries = std::move(earlier); }

  private:
    std::string        directory, basename;
    std::vector<Entry> entries;
  };

  /// Attributes of a snapshot file.
  struct SnapshotHeader
  {
    /// Simulation time [s].
    double time = 0.0;
    /// Time step number.
    std::uint64_t step = 0;
    /// 2 or 3.
    int dimension = 0;
    /// Number of particles.
    std::size_t n_particles = 0;
  };

  /// Read the attributes and particle count of the snapshot `h5_path`.
  /// Throws std::runtime_error naming the file if it cannot be read.
  SnapshotHeader read_snapshot_header(const std::string &h5_path);

  /**
   * Replace the content of `p` by the particles of the snapshot `h5_path`:
   * position, radius, velocity, spin, force, id and material are read back
   * exactly. Clump membership is not read back (every particle is free). The
   * file does not hold mass, inertia, moment, fixity or groups:
   * those arrays are sized to N and set to zero (mass, inverse_mass, inertia
   * and inverse_inertia are 0, so the caller must recompute them from the
   * material density before integrating). Throws std::runtime_error naming the
   * file if it cannot be read, a dataset is missing or has the wrong shape, or
   * its `dimension` attribute differs from `dim`.
   */
  template <int dim>
  void read_snapshot(const std::string &h5_path, ParticleStore<dim> &p);
} // namespace dem::io
