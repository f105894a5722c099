#include <dem/io/atomic_file.h>
#include <dem/io/history_writer.h>

#include <cstdio>
#include <stdexcept>

namespace dem::io
{
  namespace
  {
    /// Append `x` with 17 significant digits.
    void append_value(std::string &out, const double x)
    {
      char      buffer[32];
      const int n = std::snprintf(buffer, sizeof(buffer), "%.17g", x);
      out.append(buffer, static_cast<std::size_t>(n));
    }

    /// Throw std::invalid_argument if `s` cannot stand in a CSV header cell.
    void check_header_text(const std::string &s, const std::string &path)
    {
      if (s.find_first_of(",\n\r") != std::string::npos)
        throw std::invalid_argument("demfem io: history '" + path + "': column text '" + s +
                                    "' must not contain a comma or a line break");
    }
  } // namespace

  HistoryWriter::HistoryWriter(const std::string                               &path,
                               std::vector<std::pair<std::string, std::string>> columns,
                               std::vector<std::string> header_comments, const double flush_interval_seconds)
      : file_path(path), n_cols(columns.size())
  {
    if (path.empty())
      throw std::invalid_argument("demfem io: HistoryWriter needs a file path");
    if (columns.empty())
      throw std::invalid_argument("demfem io: history '" + path + "' has no columns");
    set_flush_interval(flush_interval_seconds);

    for (const std::string &comment : header_comments)
      {
        // One "# " line per line of the comment.
        std::size_t begin = 0;
        while (true)
          {
            const std::size_t end  = comment.find('\n', begin);
            std::string       line = comment.substr(begin,
                                              end == std::string::npos ? std::string::npos : end - begin);
            if (!line.empty() && line.back() == '\r')
              line.pop_back();
            content += "# " + line + "\n";
            if (end == std::string::npos)
              break;
            begin = end + 1;
          }
      }
    for (std::size_t c = 0; c < columns.size(); ++c)
      {
        const auto &[name, unit] = columns[c];
        check_header_text(name, path);
        check_header_text(unit, path);
        if (c > 0)
          content += ',';
        content += name;
        if (!unit.empty())
          content += " [" + unit + "]";
      }
    content += '\n';
    flush();
  }

  HistoryWriter::HistoryWriter(HistoryWriter &&other) noexcept
      : file_path(std::move(other.file_path)), n_cols(other.n_cols), rows(other.rows),
        interval(other.interval), content(std::move(other.content)), dirty(other.dirty),
        last_flush(other.last_flush)
  {
    other.file_path.clear();
    other.content.clear();
    other.dirty = false;
    other.rows  = 0;
  }

  HistoryWriter::~HistoryWriter()
  {
    if (!dirty || file_path.empty())
      return;
    try
      {
        flush();
      }
    catch (...)
      {
        // Nothing sensible to do in a destructor: the last rows are lost.
      }
  }

  void HistoryWriter::set_flush_interval(const double seconds)
  {
    if (!(seconds >= 0.0))
      throw std::invalid_argument("demfem io: history '" + file_path +
                                  "': the flush interval must be >= 0 s");
    interval = seconds;
  }

  void HistoryWriter::add_row(const std::vector<double> &values)
  {
    if (values.size() != n_cols)
      throw std::invalid_argument("demfem io: history '" + file_path + "': a row of " +
                                  std::to_string(values.size()) + " values for " + std::to_string(n_cols) +
                                  " columns");
    for (std::size_t c = 0; c < values.size(); ++c)
      {
        if (c > 0)
          content += ',';
        append_value(content, values[c]);
      }
    content += '\n';
    ++rows;
    dirty = true;

    const std::chrono::duration<double> since = Clock::now() - last_flush;
    if (since.count() >= interval)
      flush();
  }

  void HistoryWriter::flush()
  {
    if (file_path.empty())
      throw std::runtime_error("demfem io: flush of a moved-from HistoryWriter");
    write_file_atomically(file_path, content);
    dirty      = false;
    last_flush = Clock::now();
  }

  namespace
  {
    /// Column names and units of a trajectory file.
    template <int dim>
    std::vector<std::pair<std::string, std::string>> trajectory_columns()
    {
      std::vector<std::pair<std::string, std::string>> c      = {{"time", "s"}, {"id", ""}};
      const char                                      *axes[] = {"x", "y", "z"};
      for (int d = 0; d < dim; ++d)
        c.emplace_back(axes[d], "m");
      for (int d = 0; d < dim; ++d)
        c.emplace_back(std::string("v") + axes[d], "m/s");
      if (dim == 2)
        c.emplace_back("w", "rad/s");
      else
        for (int d = 0; d < 3; ++d)
          c.emplace_back(std::string("w") + axes[d], "rad/s");
      c.emplace_back("radius", "m");
      return c;
    }

    /// `ids` without repetitions, first occurrence kept.
    std::vector<std::uint64_t> unique_in_order(const std::vector<std::uint64_t> &ids)
    {
      std::vector<std::uint64_t>              out;
      std::unordered_map<std::uint64_t, bool> seen;
      for (const auto id : ids)
        if (seen.emplace(id, true).second)
          out.push_back(id);
      return out;
    }
  } // namespace

  template <int dim>
  TrajectoryWriter<dim>::TrajectoryWriter(const std::string &path, std::vector<std::uint64_t> ids,
                                          std::vector<std::string> header_comments,
                                          const double             flush_interval_seconds)
      : followed(unique_in_order(ids)),
        history(path, trajectory_columns<dim>(), std::move(header_comments), flush_interval_seconds)
  {
    for (std::size_t k = 0; k < followed.size(); ++k)
      slot_of_id.emplace(followed[k], k);
  }

  template <int dim>
  void TrajectoryWriter<dim>::write(const ParticleStore<dim> &p, const double time)
  {
    // A run that ends on a trajectory step asks for its last rows twice.
    if (written_ && time == last_time_)
      return;
    written_   = true;
    last_time_ = time;
    // One pass over the store finds the current local index of every followed id.
    constexpr std::size_t    absent = static_cast<std::size_t>(-1);
    std::vector<std::size_t> index(followed.size(), absent);
    for (std::size_t i = 0; i < p.id.size(); ++i)
      {
        const auto it = slot_of_id.find(p.id[i]);
        if (it != slot_of_id.end() && index[it->second] == absent)
          index[it->second] = i;
      }

    std::vector<double> row;
    row.reserve(history.n_columns());
    for (std::size_t k = 0; k < followed.size(); ++k)
      {
        const std::size_t i = index[k];
        if (i == absent)
          continue;
        row.clear();
        row.push_back(time);
        row.push_back(static_cast<double>(p.id[i]));
        for (int d = 0; d < dim; ++d)
          row.push_back(p.position[i][d]);
        for (int d = 0; d < dim; ++d)
          row.push_back(p.velocity[i][d]);
        for (int r = 0; r < n_rotations<dim>; ++r)
          row.push_back(p.spin[i][r]);
        row.push_back(p.radius[i]);
        history.add_row(row);
      }
  }

  template class TrajectoryWriter<2>;
  template class TrajectoryWriter<3>;
} // namespace dem::io
