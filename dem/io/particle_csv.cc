#include <dem/io/particle_csv.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace dem::io
{
  namespace
  {
    std::vector<std::string> split_csv(const std::string &line)
    {
      std::vector<std::string> out;
      std::string              item;
      std::istringstream       in(line);
      while (std::getline(in, item, ','))
        {
          const auto b = item.find_first_not_of(" \t\r");
          const auto e = item.find_last_not_of(" \t\r");
          out.push_back(b == std::string::npos ? "" : item.substr(b, e - b + 1));
        }
      return out;
    }

    /// No coordinate, radius, velocity or spin of a model is larger.
    constexpr double largest_value = 1e6;

    /// A decimal number ("-1.5e-3"), nothing else: no hexadecimal, no inf or nan.
    bool decimal(const std::string &cell, double &value)
    {
      static const std::regex number("[+-]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][+-]?[0-9]+)?");
      if (!std::regex_match(cell, number))
        return false;
      value = std::strtod(cell.c_str(), nullptr);
      return true;
    }
  } // namespace

  template <int dim>
  std::vector<ParticleRecord<dim>> read_particle_csv(const std::string &path)
  {
    std::ifstream in(path);
    if (!in)
      throw std::runtime_error("cannot open particle file '" + path + "'");
    const char *axes[3]  = {"x", "y", "z"};
    const char *vels[3]  = {"vx", "vy", "vz"};
    const char *spins[3] = {"wx", "wy", "wz"};

    std::string                          line;
    std::size_t                          line_no = 0;
    std::map<std::string, int>           column;
    std::size_t                          header_cells = 0;
    std::map<std::uint64_t, std::size_t> first_line_of; // by id
    std::vector<ParticleRecord<dim>>     out;
    while (std::getline(in, line))
      {
        ++line_no;
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#')
          continue;
        const auto cells = split_csv(line);
        if (column.empty())
          {
            for (std::size_t c = 0; c < cells.size(); ++c)
              if (!column.emplace(cells[c], static_cast<int>(c)).second)
                throw std::runtime_error(path + ", line " + std::to_string(line_no) + ": the column '" +
                                         cells[c] + "' is named twice in the header");
            header_cells = cells.size();
            std::vector<std::string> required{"radius"};
            for (int d = 0; d < dim; ++d)
              required.push_back(axes[d]);
            for (const auto &r : required)
              if (!column.count(r))
                throw std::runtime_error(path + ", line " + std::to_string(line_no) +
                                         ": the header lacks the column '" + r + "' (required: x, y" +
                                         (dim == 3 ? ", z" : "") + ", radius)");
            continue;
          }
        if (cells.size() > header_cells)
          throw std::runtime_error(path + ", line " + std::to_string(line_no) + ": " +
                                   std::to_string(cells.size()) + " cells, the header names " +
                                   std::to_string(header_cells) + " columns");
        const auto where = [&](const std::string &name) {
          return path + ", line " + std::to_string(line_no) + ", column '" + name + "'";
        };
        auto number = [&](const std::string &name, const double fallback) {
          const auto it = column.find(name);
          if (it == column.end())
            return fallback;
          if (static_cast<std::size_t>(it->second) >= cells.size() || cells[it->second].empty())
            throw std::runtime_error(path + ", line " + std::to_string(line_no) + ": no value in column '" +
                                     name + "'");
          const std::string &cell = cells[it->second];
          double             v    = 0;
          if (!decimal(cell, v))
            throw std::runtime_error(where(name) + ": expected a decimal number, got '" + cell + "'");
          if (!(std::abs(v) <= largest_value) || (v != 0 && !std::isnormal(v)))
            throw std::runtime_error(where(name) +
                                     ": expected a finite number of magnitude 0 or 2.2e-308 to 1e6, "
                                     "got '" +
                                     cell + "'");
          return v;
        };
        ParticleRecord<dim> p;
        for (int d = 0; d < dim; ++d)
          {
            p.position[d] = number(axes[d], 0);
            p.velocity[d] = number(vels[d], 0);
          }
        p.radius = number("radius", 0);
        if (!(p.radius > 0))
          throw std::runtime_error(path + ", line " + std::to_string(line_no) +
                                   ", column 'radius': expected a positive radius");
        if constexpr (dim == 2)
          p.spin[0] = number("w", number("wz", 0));
        else
          for (int d = 0; d < 3; ++d)
            p.spin[d] = number(spins[d], 0);
        if (column.count("material") && static_cast<std::size_t>(column["material"]) < cells.size())
          p.material = cells[column["material"]];
        if (column.count("id"))
          {
            const std::string cell = static_cast<std::size_t>(column["id"]) < cells.size()
                                         ? cells[column["id"]]
                                         : std::string();
            // Ids are written to the history and the snapshots as doubles: exact up to 2^53.
            const bool digits = !cell.empty() && cell.size() <= 16 &&
                                cell.find_first_not_of("0123456789") == std::string::npos;
            const std::uint64_t id = digits ? std::stoull(cell) : 0;
            if (id < 1 || id > (std::uint64_t(1) << 53))
              throw std::runtime_error(where("id") +
                                       ": expected an integer from 1 to 2^53 = 9007199254740992, got '" +
                                       cell + "'");
            const auto [seen, fresh] = first_line_of.emplace(id, line_no);
            if (!fresh)
              throw std::runtime_error(where("id") + ": id " + cell + " already given at line " +
                                       std::to_string(seen->second) + " (ids must be unique)");
            p.id = id;
          }
        p.line = line_no;
        out.push_back(p);
      }
    if (column.empty())
      throw std::runtime_error("particle file '" + path + "' has no header line");
    return out;
  }

  template <int dim>
  bool find_overlap(const std::vector<ParticleRecord<dim>> &records, const double ratio, RecordOverlap &found)
  {
    double largest = 0;
    for (const auto &r : records)
      largest = std::max(largest, r.radius);
    if (records.size() < 2 || !(largest > 0))
      return false;
    const double cell = 2 * largest;
    using Key         = std::array<std::int64_t, dim>;
    const auto key_of = [&](const Vector<dim> &x) {
      Key k;
      for (int d = 0; d < dim; ++d)
        k[d] = static_cast<std::int64_t>(std::clamp(std::floor(x[d] / cell), -4e18, 4e18));
      return k;
    };
    std::map<Key, std::vector<std::size_t>> grid;
    for (std::size_t i = 0; i < records.size(); ++i)
      grid[key_of(records[i].position)].push_back(i);
    for (std::size_t i = 0; i < records.size(); ++i)
      {
        const Key   home = key_of(records[i].position);
        std::size_t best = i;
        double      deep = 0;
        for (int n = 0; n < (dim == 2 ? 9 : 27); ++n)
          {
            Key k = home;
            for (int d = 0, m = n; d < dim; ++d, m /= 3)
              k[d] += m % 3 - 1;
            const auto it = grid.find(k);
            if (it == grid.end())
              continue;
            for (const std::size_t j : it->second)
              {
                if (j >= best) // later partners, and i itself
                  continue;
                const double gap = (records[i].position - records[j].position).norm() - records[i].radius -
                                   records[j].radius;
                const double depth = -gap / std::min(records[i].radius, records[j].radius);
                if (depth > ratio)
                  {
                    best = j;
                    deep = depth;
                  }
              }
          }
        if (best < i)
          {
            found = {best, i, deep};
            return true;
          }
      }
    return false;
  }

  template bool find_overlap<2>(const std::vector<ParticleRecord<2>> &, double, RecordOverlap &);
  template bool find_overlap<3>(const std::vector<ParticleRecord<3>> &, double, RecordOverlap &);
  template std::vector<ParticleRecord<2>> read_particle_csv<2>(const std::string &);
  template std::vector<ParticleRecord<3>> read_particle_csv<3>(const std::string &);
} // namespace dem::io
