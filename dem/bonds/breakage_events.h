// The record of bond breakages: what a study writes as its crack file.
#pragma once

#include <dem/bonds/bond_list.h>

#include <algorithm>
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
    Vector<dim>  position = Vector<dim>::Zero();
    BreakageMode mode     = BreakageMode::none;
    BondKind     kind     = BondKind::parallel;
    /// Ids of the two particles.
    std::uint64_t id_i = 0, id_j = 0;
    /// Index of the bond in the bond list.
    std::uint64_t bond = 0;
    /// The bond's axis at breakage: the unit vector from the first particle's
    /// centre to the second's. The crack lies across it.
    Vector<dim> normal = Vector<dim>::Unit(0);
    /// Half the width of the crack [m]: the parallel bond's radius; for a
    /// contact bond the smaller particle radius.
    double radius = 0;
  };

  /// Half the width of the crack a broken bond leaves: a parallel bond's
  /// radius; for a contact bond (radius 0) the smaller particle radius.
  inline double crack_radius(const BondKind kind, const double bond_radius, const double r_i,
                             const double r_j)
  {
    return kind == BondKind::parallel ? bond_radius : std::min(r_i, r_j);
  }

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
    void write_breakage_events(const std::string &path, const std::vector<BreakageEvent<dim>> &events);

    /**
     * Write `events` as crack glyphs for ParaView, a VTK XML PolyData file
     * (`.vtp`), atomically: each crack a segment (2D, in the plane z = 0) or a
     * 16-sided polygon (3D) centred on the bond's centre, across the bond's
     * axis, of half-width `radius`: the crack pattern PFC users know. Cell
     * data: `mode` (1 tension, 2 shear), `kind` (0 parallel, 1 contact), `time`
     * [s] (to threshold the cracks formed by a time). Throws std::runtime_error
     * if the file cannot be written.
     */
    template <int dim>
    void write_crack_glyphs(const std::string &path, const std::vector<BreakageEvent<dim>> &events);

    /// Both files of a study's cracks: `dir`/cracks.csv (write_breakage_events)
    /// and `dir`/cracks.vtp (write_crack_glyphs).
    template <int dim>
    void write_crack_files(const std::string &dir, const std::vector<BreakageEvent<dim>> &events);
  } // namespace io
} // namespace dem
