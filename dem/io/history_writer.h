// CSV time histories (one row per output time) and per-particle trajectories.
//
// The file is kept in memory and rewritten as a whole with
// write_file_atomically, so a reader or an interrupted run never sees a
// half-written row. Values are printed with 17 significant digits and read back
// exactly with std::strtod.
#pragma once

#include <dem/core/particle_store.h>

// dimension.h calls Vector<3>::cross, which Eigen defines in <Eigen/Geometry>.
#include <Eigen/Geometry>

#include <chrono>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace dem::io
{
  /**
   * A CSV time history. The file starts with the comment lines, each prefixed
   * by "# ", then one header row `name [unit],name [unit],...` (just `name`
   * where the unit is empty), then one row of values per add_row().
   *
   * The file is written when constructed (header only), by flush(), by add_row()
   * when more than flush_interval_seconds have passed since the last write, and
   * by the destructor (which never throws).
   */
  class HistoryWriter
  {
  public:
    /// A history at `path` (parent directories created) with the columns
    /// (name, unit) and the comment lines `header_comments` (e.g. sign
    /// conventions). Throws std::invalid_argument if there are no columns or a
    /// name or unit holds a comma or a line break, std::runtime_error if the
    /// file cannot be written.
    HistoryWriter(const std::string &path, std::vector<std::pair<std::string, std::string>> columns,
                  std::vector<std::string> header_comments = {}, double flush_interval_seconds = 5.0);

    HistoryWriter(const HistoryWriter &)            = delete;
    HistoryWriter &operator=(const HistoryWriter &) = delete;
    HistoryWriter &operator=(HistoryWriter &&)      = delete;

    /// Take over the rows of `other`, which then writes nothing any more.
    HistoryWriter(HistoryWriter &&other) noexcept;

    /// Flush; errors are swallowed (a destructor must not throw).
    ~HistoryWriter();

    /// Append one row. Throws std::invalid_argument if values.size() differs
    /// from n_columns(); writes the file if the flush interval has passed.
    void add_row(const std::vector<double> &values);

    /// Rewrite the file now (atomically). Throws std::runtime_error on failure.
    void flush();

    /// Number of rows added so far.
    std::size_t n_rows() const { return rows; }

    /// Number of columns.
    std::size_t n_columns() const { return n_cols; }

    /// The file written.
    const std::string &path() const { return file_path; }

    /// Time between automatic writes from add_row() [s]; 0 writes every row.
    void set_flush_interval(double seconds);

    /// Time between automatic writes from add_row() [s].
    double flush_interval() const { return interval; }

  private:
    using Clock = std::chrono::steady_clock;

    std::string       file_path;
    std::size_t       n_cols   = 0;
    std::size_t       rows     = 0;
    double            interval = 5.0;
    std::string       content;
    bool              dirty = false;
    Clock::time_point last_flush;
  };

  /**
   * Trajectories of chosen particles as a CSV history: one row per requested
   * particle present in the store at each write(), with the columns
   *   2D: time [s], id, x [m], y [m], vx [m/s], vy [m/s], w [rad/s], radius [m]
   *   3D: time [s], id, x [m], y [m], z [m], vx [m/s], vy [m/s], vz [m/s],
   *       wx [rad/s], wy [rad/s], wz [rad/s], radius [m].
   * Rows of one time are in the order of the requested ids; ids absent from
   * the store are skipped; a second write() at the time of the last one
   * writes nothing. The store is scanned afresh at every write() (it is
   * reordered between calls). Ids are printed as doubles: exact below 2^53.
   */
  template <int dim>
  class TrajectoryWriter
  {
  public:
    /// Follow the particles `ids` (duplicates ignored), writing to `path`.
    TrajectoryWriter(const std::string &path, std::vector<std::uint64_t> ids,
                     std::vector<std::string> header_comments = {}, double flush_interval_seconds = 5.0);

    /// Append the rows of the followed particles of `p` at time `time` [s].
    void write(const ParticleStore<dim> &p, double time);

    /// Rewrite the file now.
    void flush() { history.flush(); }

    /// Number of rows written so far (all particles, all times).
    std::size_t n_rows() const { return history.n_rows(); }

    /// The followed ids, in output order.
    const std::vector<std::uint64_t> &ids() const { return followed; }

  private:
    std::vector<std::uint64_t>                     followed;
    std::unordered_map<std::uint64_t, std::size_t> slot_of_id;
    HistoryWriter                                  history;
    bool                                           written_   = false;
    double                                         last_time_ = 0;
  };
} // namespace dem::io
