#include <dem/io/particle_csv.h>

#include <fstream>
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

    std::string                      line;
    std::size_t                      line_no = 0;
    std::map<std::string, int>       column;
    std::vector<ParticleRecord<dim>> out;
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
              column[cells[c]] = static_cast<int>(c);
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
        auto number = [&](const std::string &name, const double fallback) {
          const auto it = column.find(name);
          if (it == column.end())
            return fallback;
          if (static_cast<std::size_t>(it->second) >= cells.size() || cells[it->second].empty())
            throw std::runtime_error(path + ", line " + std::to_string(line_no) + ": no value in column '" +
                                     name + "'");
          try
            {
              std::size_t  used = 0;
              const double v    = std::stod(cells[it->second], &used);
              if (used != cells[it->second].size())
                throw std::invalid_argument("trailing text");
              return v;
            }
          catch (const std::exception &)
            {
              throw std::runtime_error(path + ", line " + std::to_string(line_no) + ", column '" + name +
                                       "': expected a number, got '" + cells[it->second] + "'");
            }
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
            const double id = number("id", 0);
            if (id < 1 || id != static_cast<double>(static_cast<std::uint64_t>(id)))
              throw std::runtime_error(path + ", line " + std::to_string(line_no) +
                                       ", column 'id': expected a positive integer");
            p.id = static_cast<std::uint64_t>(id);
          }
        out.push_back(p);
      }
    if (column.empty())
      throw std::runtime_error("particle file '" + path + "' has no header line");
    return out;
  }

  template std::vector<ParticleRecord<2>> read_particle_csv<2>(const std::string &);
  template std::vector<ParticleRecord<3>> read_particle_csv<3>(const std::string &);
} // namespace dem::io
