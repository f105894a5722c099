// The touching contacts of a model as force-chain segments for output.
#pragma once

#include <dem/io/snapshot_writer.h>
#include <dem/simulation.h>

namespace dem
{
  /// Every touching contact as a segment: particle-particle contacts from centre
  /// to centre, wall contacts from the centre to the contact point; with the
  /// force on the first body and the (compressive) normal force.
  template <int dim>
  io::ContactChains<dim> force_chains(const Simulation<dim> &sim)
  {
    io::ContactChains<dim> out;
    const auto            &p     = sim.particles;
    const auto            &c     = sim.contacts();
    const auto            &force = c.pair_forces();
    for (std::size_t k = 0; k < c.size(); ++k)
      if (c.touching[k])
        {
          const auto        i = c.pairs.row_of[k], j = c.pairs.column[k];
          const Vector<dim> n = (p.position[j] - p.position[i]).normalized();
          out.from.push_back(p.position[i]);
          out.to.push_back(p.position[j]);
          out.force.push_back(force[k]);
          out.normal_force.push_back(-force[k].dot(n));
        }
    const auto &w = sim.wall_contacts();
    for (std::size_t k = 0; k < w.size(); ++k)
      if (w.touching[k])
        {
          const auto        i = w.particle[k];
          const Vector<dim> n = (w.contact_point[k] - p.position[i]).normalized();
          out.from.push_back(p.position[i]);
          out.to.push_back(w.contact_point[k]);
          out.force.push_back(w.force[k]);
          out.normal_force.push_back(-w.force[k].dot(n));
        }
    return out;
  }
} // namespace dem
