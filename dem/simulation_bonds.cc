// Bonds of a Simulation: installation, the bonded contacts, breakage records.
#include <dem/generate/random_stream.h>
#include <dem/simulation.h>

#include <algorithm>
#include <cmath>

namespace dem
{
  template <int dim>
  std::vector<std::pair<std::uint32_t, std::uint32_t>>
  Simulation<dim>::bond_candidates(const BondSelection<dim> &selection) const
  {
    const std::size_t                                    n = particles.size();
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    if (n < 2)
      return out;
    if (!std::isfinite(selection.gap) || !std::isfinite(selection.gap_ratio))
      throw std::invalid_argument("bond selection: the gap tolerances must be finite");
    std::vector<std::uint8_t> passes(n, 1);
    if (selection.filter)
      for (std::size_t i = 0; i < n; ++i)
        passes[i] = selection.filter(particles, i) ? 1 : 0;

    // A search whose skin covers the largest tolerance finds every candidate.
    const double r_max       = *std::max_element(particles.radius.begin(), particles.radius.end());
    const double largest_gap = std::max(0.0, selection.gap + std::max(0.0, selection.gap_ratio) * r_max);
    NeighbourSearch<dim> search;
    PairIndex            index;
    search.build(particles.position, particles.radius, largest_gap + 1e-6 * r_max, index);

    // Pairs that already have an intact bond, by ids.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> bonded;
    for (std::size_t b = 0; b < bonds_.size(); ++b)
      if (bonds_.state[b] == bond_state::intact)
        bonded.emplace_back(std::min(bonds_.id_i[b], bonds_.id_j[b]),
                            std::max(bonds_.id_i[b], bonds_.id_j[b]));
    std::sort(bonded.begin(), bonded.end());

    for (std::size_t k = 0; k < index.n_pairs(); ++k)
      {
        std::uint32_t i = index.row_of[k], j = index.column[k];
        if (!passes[i] || !passes[j])
          continue;
        if (particles.in_clump(i) && particles.clump[i] == particles.clump[j])
          continue; // pebbles of one clump are one rigid body
        if (selection.pair_filter && !selection.pair_filter(particles, i, j))
          continue;
        const double gap = (particles.position[j] - particles.position[i]).norm() - particles.radius[i] -
                           particles.radius[j];
        const double tolerance = selection.gap +
                                 selection.gap_ratio * std::min(particles.radius[i], particles.radius[j]);
        if (!(gap <= tolerance))
          continue;
        if (particles.id[i] > particles.id[j])
          std::swap(i, j);
        if (std::binary_search(bonded.begin(), bonded.end(),
                               std::make_pair(particles.id[i], particles.id[j])))
          continue;
        out.emplace_back(i, j);
      }
    std::sort(out.begin(), out.end(), [&](const auto &a, const auto &b) {
      return std::make_pair(particles.id[a.first], particles.id[a.second]) <
             std::make_pair(particles.id[b.first], particles.id[b.second]);
    });
    return out;
  }

  template <int dim>
  std::size_t Simulation<dim>::install_parallel_bonds(const ParallelBondParameters &p,
                                                      const BondSelection<dim>     &selection)
  {
    p.check();
    if (!initialized_)
      initialize();
    const auto   pairs  = bond_candidates(selection);
    const double tan_fa = std::tan(p.friction_angle * pi / 180.0);
    RandomStream stream(p.seed);
    for (const auto &[i, j] : pairs)
      {
        const std::size_t b   = bonds_.add(BondKind::parallel, i, j, particles.id[i], particles.id[j]);
        const double      r_i = particles.radius[i], r_j = particles.radius[j];
        bonds_.radius[b] = p.radius_multiplier * std::min(r_i, r_j);
        if (p.effective_modulus > 0)
          std::tie(bonds_.normal_stiffness[b], bonds_.shear_stiffness[b]) =
              parallel_bond_stiffness_from_modulus(p.effective_modulus, p.stiffness_ratio, r_i, r_j);
        else
          {
            bonds_.normal_stiffness[b] = p.normal_stiffness;
            bonds_.shear_stiffness[b]  = p.shear_stiffness;
          }
        bonds_.tensile_strength[b] = draw_strength(p.tensile_strength, stream);
        bonds_.shear_strength[b]   = draw_strength(p.cohesion, stream);
        bonds_.friction_tangent[b] = tan_fa;
        bonds_.moment_factor[b]    = p.moment_contribution;
      }
    bonds_added();
    return pairs.size();
  }

  template <int dim>
  std::size_t Simulation<dim>::install_contact_bonds(const ContactBondParameters &p,
                                                     const BondSelection<dim>    &selection)
  {
    p.check();
    if (!initialized_)
      initialize();
    const auto   pairs = bond_candidates(selection);
    RandomStream stream(p.seed);
    for (const auto &[i, j] : pairs)
      {
        const double r_i = particles.radius[i], r_j = particles.radius[j];
        auto [kn, ks] = force_model_->linear_stiffness(particles.material[i], particles.material[j], r_i,
                                                       r_j);
        if (p.normal_stiffness > 0)
          kn = p.normal_stiffness;
        if (p.shear_stiffness > 0)
          ks = p.shear_stiffness;
        const std::size_t b        = bonds_.add(BondKind::contact, i, j, particles.id[i], particles.id[j]);
        bonds_.normal_stiffness[b] = kn;
        bonds_.shear_stiffness[b]  = ks;
        bonds_.compression_stiffness[b] = p.compression_stiffness < 0 ? kn : p.compression_stiffness;
        // Glued as it is: a touching pair keeps its normal and shear force, a
        // pair across a gap is unloaded at that gap.
        const double overlap        = r_i + r_j - (particles.position[j] - particles.position[i]).norm();
        bonds_.reference_overlap[b] = std::min(overlap, 0.0);
        const double shortening     = overlap - bonds_.reference_overlap[b];
        bonds_.normal_force[b]      = -(shortening > 0 ? bonds_.compression_stiffness[b] : kn) * shortening;
        const std::size_t k         = contacts_.find(i, j);
        if (k < contacts_.size() && contacts_.touching[k])
          // The contact's history is the force on its first particle, the smaller index.
          bonds_.shear_force[b] = i < j ? contacts_.shear_force[k] : Vector<dim>(-contacts_.shear_force[k]);
        bonds_.tensile_strength[b] = draw_strength(p.normal_strength, stream);
        bonds_.shear_strength[b]   = draw_strength(p.shear_strength, stream);
      }
    bonds_added();
    return pairs.size();
  }

  template <int dim>
  void Simulation<dim>::bonds_added()
  {
    bonds_.index_particles(particles.size());
    mark_bonded_contacts();
    if (settings_.time_step <= 0)
      choose_time_step();
  }

  template <int dim>
  void Simulation<dim>::mark_bonded_contacts()
  {
    for (std::size_t b = 0; b < bonds_.size(); ++b)
      if (bonds_.kind[b] == BondKind::contact && bonds_.state[b] == bond_state::intact)
        {
          const std::size_t k = contacts_.find(bonds_.particle_i[b], bonds_.particle_j[b]);
          if (k < contacts_.size())
            {
              contacts_.bonded[k] = 1;
              contacts_.shear_force[k].setZero();
            }
        }
  }

  template <int dim>
  void Simulation<dim>::record_breakages()
  {
    // The forces were computed for the positions at the end of this step.
    const double t = time_ + dt_;
    for (std::size_t b = 0; b < bonds_.size(); ++b)
      {
        if (bonds_.state[b] != bond_state::breaking)
          continue;
        const std::uint32_t i = bonds_.particle_i[b], j = bonds_.particle_j[b];
        const Vector<dim>   d       = particles.position[j] - particles.position[i];
        const double        dist    = d.norm();
        const Vector<dim>   n       = dist > 0 ? Vector<dim>(d / dist) : Vector<dim>::Unit(0);
        const double        overlap = particles.radius[i] + particles.radius[j] - dist;
        BreakageEvent<dim>  e;
        e.time     = t;
        e.position = particles.position[i] + (particles.radius[i] - 0.5 * overlap) * n;
        e.mode     = bonds_.mode[b];
        e.kind     = bonds_.kind[b];
        e.id_i     = bonds_.id_i[b];
        e.id_j     = bonds_.id_j[b];
        e.bond     = b;
        e.normal   = n;
        e.radius   = crack_radius(bonds_.kind[b], bonds_.radius[b], particles.radius[i], particles.radius[j]);
        breakage_events_.push_back(e);
        (e.mode == BreakageMode::tension ? n_broken_tension_ : n_broken_shear_) += 1;
        bonds_.state[b] = bond_state::broken;

        if (bonds_.kind[b] == BondKind::contact)
          {
            // The pair becomes an ordinary contact; broken in shear while
            // touching, it carries the bond's shear force on.
            const std::size_t k = contacts_.find(i, j);
            if (k < contacts_.size())
              {
                contacts_.bonded[k] = 0;
                if (e.mode == BreakageMode::shear && overlap > 0)
                  {
                    contacts_.shear_force[k] = i < j ? bonds_.shear_force[b]
                                                     : Vector<dim>(-bonds_.shear_force[b]);
                    contacts_.touching[k]    = 1;
                  }
              }
          }
      }
  }

#define DEMFEM_INSTANTIATE_BONDS(dim)                                                                        \
  template std::vector<std::pair<std::uint32_t, std::uint32_t>> Simulation<dim>::bond_candidates(            \
      const BondSelection<dim> &) const;                                                                     \
  template std::size_t Simulation<dim>::install_parallel_bonds(const ParallelBondParameters &,               \
                                                               const BondSelection<dim> &);                  \
  template std::size_t Simulation<dim>::install_contact_bonds(const ContactBondParameters &,                 \
                                                              const BondSelection<dim> &);                   \
  template void        Simulation<dim>::bonds_added();                                                       \
  template void        Simulation<dim>::mark_bonded_contacts();                                              \
  template void        Simulation<dim>::record_breakages();
  DEMFEM_INSTANTIATE_BONDS(2)
  DEMFEM_INSTANTIATE_BONDS(3)
#undef DEMFEM_INSTANTIATE_BONDS
} // namespace dem
