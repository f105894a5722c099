// Particles as a VTK unstructured grid of vertices (.vtu): the format that a
// ParaView collection (.pvd) can put beside a finite-element field in one time
// series (the coupled studies' output of both sides).
#pragma once

#include <dem/core/particle_store.h>

#include <string>
#include <vector>

namespace dem::io
{
  /// Write the particles of `p` to `path` (atomically) as an ASCII .vtu: one
  /// vertex per particle, with point data radius, velocity, displacement
  /// (position less `reference`, if that holds one point per particle),
  /// share (the coupled model's alpha), id and material. Throws
  /// std::runtime_error naming the file if it cannot be written, and
  /// std::invalid_argument for a reference of another size.
  template <int dim>
  void write_particle_vtu(const std::string &path, const ParticleStore<dim> &p,
                          const std::vector<Vector<dim>> &reference = {});
} // namespace dem::io
