// The record of bond breakages: what a study writes as its crack file.
#pragma once

#include <dem/bonds/bond_list.h>

#include <cstdint>
#include <string>
#include <vector>

namespace dem
{
  /// One bond breakage.
  template <int dim>
  struct BreakageEvent
  {
    /// Time of the step in which the bond broke [s].
    double time = 0;
    /// The bond's centre (the contact point, mid-way across the gap) [m].
    Vector<dim> position = Vector<dim>::Zero();
    BreakageMode mode = BreakageMode::none;
    BondKind     kind = BondKind::parallel;
    /// Ids of the two particles.
    std::uint64_t id_i = 0, id_j = 0;
    /// Index of the bond in the bond list.
    std::uint64_t bond = 0;
  };

  /// "tension" or "shear" ("none" for an intact bond).
  const char *breakage_mode_name(BreakageMode mode);

  /// "parallel" or "contact".
  const char *bond_kind_name(BondKind kind);

  namespace io
  {
    /**
     * Write `events` as CSV to `path`, atomically (io::write_file_atomically):
     * comment lines starting with '#', then the header
     * `time [s],x [m],y [m](,z [m]),mode,kind,id_1,id_2,bond`, then one row per
     * event in the order of the events (mode: tension|shear, kind:
     * parallel|contact). Numbers with 17 significant digits. Throws
     * std::runtime_error if the file cannot be written.
     */
    template <int dim>
    void write_breakage_events(const std::string                     &path,
                               const std::vector<BreakageEvent<dim>> &events);
  } // namespace io
} // namespace dem
