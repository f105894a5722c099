#include <dem/bonds/breakage_events.h>
#include <dem/io/atomic_file.h>

#include <iomanip>
#include <sstream>

namespace dem
{
  const char *breakage_mode_name(const BreakageMode mode)
  {
    switch (mode)
      {
        case BreakageMode::tension:
          return "tension";
        case BreakageMode::shear:
          return "shear";
        default:
          return "none";
      }
  }

  const char *bond_kind_name(const BondKind kind)
  {
    return kind == BondKind::parallel ? "parallel" : "contact";
  }

  namespace io
  {
    template <int dim>
    void write_breakage_events(const std::string                     &path,
                               const std::vector<BreakageEvent<dim>> &events)
    {
      std::ostringstream out;
      out << "# bond breakage events, one row per broken bond\n"
          << "# x" << (dim == 3 ? ", y, z" : ", y")
          << ": the bond's centre at breakage; mode: tension|shear; kind: parallel|contact;"
             " id_1, id_2: particle ids; bond: index in the bond list\n";
      out << "time [s],x [m],y [m]" << (dim == 3 ? ",z [m]" : "") << ",mode,kind,id_1,id_2,bond\n";
      out << std::setprecision(17);
      for (const auto &e : events)
        {
          out << e.time;
          for (int d = 0; d < dim; ++d)
            out << ',' << e.position[d];
          out << ',' << breakage_mode_name(e.mode) << ',' << bond_kind_name(e.kind) << ','
              << e.id_i << ',' << e.id_j << ',' << e.bond << '\n';
        }
      write_file_atomically(path, out.str());
    }

    template void write_breakage_events<2>(const std::string &,
                                           const std::vector<BreakageEvent<2>> &);
    template void write_breakage_events<3>(const std::string &,
                                           const std::vector<BreakageEvent<3>> &);
  } // namespace io
} // namespace dem
