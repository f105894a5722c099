// Fragments of agglomerates: the pebbles of one agglomerate joined by intact
// bonds, their sizes, and their gradation (docs/breakage.md).
#pragma once

#include <dem/generate/agglomerate.h>
#include <dem/measure/gradation.h>
#include <dem/simulation.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace dem
{
  /// One fragment: a connected set of pebbles of one agglomerate.
  struct Fragment
  {
    std::uint32_t agglomerate = 0;
    std::size_t   n_pebbles   = 0;
    /// Total pebble volume [m^3] (2D: area times unit thickness) and mass [kg].
    double volume = 0, mass = 0;
  };

  /// The diameter of the disc (2D) or sphere (3D) of volume `volume`: the size of
  /// a fragment (2D: d = 2 sqrt(A / pi); 3D: d = (6 V / pi)^(1/3)).
  template <int dim>
  double equivalent_diameter(const double volume)
  {
    return dim == 2 ? 2.0 * std::sqrt(volume / pi) : std::cbrt(6.0 * volume / pi);
  }

  /**
   * The fragments of the agglomerates of `sim`: the connected components of
   * the graph of its pebbles (particles with an agglomerate in `map`) and its
   * intact bonds that join two pebbles of one agglomerate (union-find). The
   * order is deterministic whatever the particles' order in the arrays:
   * pebbles are taken by id, fragments listed by agglomerate, then by their
   * smallest pebble id, and sums run in id order.
   */
  template <int dim>
  std::vector<Fragment> agglomerate_fragments(const Simulation<dim> &sim, const AgglomerateMap &map)
  {
    const auto              &p = sim.particles;
    std::vector<std::size_t> order; // the pebbles' local indices, by id
    for (std::size_t i = 0; i < p.size(); ++i)
      if (map.of(p.id[i]) != AgglomerateMap::none)
        order.push_back(i);
    std::sort(order.begin(), order.end(),
              [&](const std::size_t a, const std::size_t b) { return p.id[a] < p.id[b]; });
    // Position in `order` of each local index.
    std::vector<std::size_t> rank(p.size(), order.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      rank[order[k]] = k;
    // Union-find over ranks; the root of a set is its smallest rank (so its
    // smallest pebble id).
    std::vector<std::size_t> parent(order.size());
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    auto find = [&](std::size_t x) {
      while (parent[x] != x)
        x = parent[x] = parent[parent[x]];
      return x;
    };
    const auto &b = sim.bonds();
    for (std::size_t k = 0; k < b.size(); ++k)
      {
        if (b.state[k] != bond_state::intact)
          continue;
        const std::size_t u = rank[b.particle_i[k]], v = rank[b.particle_j[k]];
        if (u == order.size() || v == order.size() || map.of(b.id_i[k]) != map.of(b.id_j[k]))
          continue; // not a bond within an agglomerate
        const std::size_t ru = find(u), rv = find(v);
        if (ru != rv)
          parent[std::max(ru, rv)] = std::min(ru, rv);
      }
    // Fragments in order of their roots, then sorted by agglomerate (stable:
    // by smallest pebble id within one).
    std::vector<std::size_t> fragment_of(order.size(), order.size());
    std::vector<Fragment>    out;
    for (std::size_t k = 0; k < order.size(); ++k)
      {
        const std::size_t root = find(k);
        if (fragment_of[root] == order.size())
          {
            fragment_of[root] = out.size();
            Fragment f;
            f.agglomerate = map.of(p.id[order[k]]);
            out.push_back(f);
          }
        Fragment &f = out[fragment_of[root]];
        ++f.n_pebbles;
        f.volume += Dimension<dim>::volume(p.radius[order[k]]);
        f.mass += p.mass[order[k]];
      }
    std::stable_sort(out.begin(), out.end(),
                     [](const Fragment &x, const Fragment &y) { return x.agglomerate < y.agglomerate; });
    return out;
  }

  /// The gradation by mass of fragments: sizes their equivalent diameters,
  /// weights their masses.
  template <int dim>
  GradationCurve fragment_gradation(const std::vector<Fragment> &fragments)
  {
    std::vector<double> sizes, masses;
    for (const auto &f : fragments)
      {
        sizes.push_back(equivalent_diameter<dim>(f.volume));
        masses.push_back(f.mass);
      }
    if (sizes.empty())
      throw std::invalid_argument("fragment_gradation: no fragment");
    return GradationCurve(std::move(sizes), std::move(masses));
  }

  /// The gradation of whole agglomerates (each one fragment of all its pebbles):
  /// the initial gradation of an agglomerate specimen.
  template <int dim>
  GradationCurve whole_agglomerate_gradation(const ParticleStore<dim> &p, const AgglomerateMap &map)
  {
    std::vector<Fragment>    whole(map.n_agglomerates());
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(),
              [&](const std::size_t a, const std::size_t b) { return p.id[a] < p.id[b]; });
    for (const std::size_t i : order)
      {
        const auto a = map.of(p.id[i]);
        if (a == AgglomerateMap::none)
          continue;
        whole[a].agglomerate = a;
        ++whole[a].n_pebbles;
        whole[a].volume += Dimension<dim>::volume(p.radius[i]);
        whole[a].mass += p.mass[i];
      }
    whole.erase(std::remove_if(whole.begin(), whole.end(),
                               [](const Fragment &f) { return f.n_pebbles == 0; }),
                whole.end());
    return fragment_gradation<dim>(whole);
  }

  /// Agglomerates that have split into two fragments or more.
  inline std::size_t n_split_agglomerates(const std::vector<Fragment> &fragments)
  {
    std::size_t n = 0;
    for (std::size_t k = 1; k < fragments.size(); ++k)
      if (fragments[k].agglomerate == fragments[k - 1].agglomerate &&
          (k == 1 || fragments[k - 2].agglomerate != fragments[k].agglomerate))
        ++n;
    return n;
  }
} // namespace dem
