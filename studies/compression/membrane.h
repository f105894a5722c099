// The flexible membrane of the 2D biaxial test: two chains of bonded discs
// along the sides of the specimen, loaded by the confining pressure.
#pragma once

#include <dem/bonds/bond_parameters.h>
#include <dem/simulation.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace studies::compression
{
  /**
   * A flexible membrane in 2D (PFC users' "membrane" boundary; Cheung and
   * O'Sullivan 2008, Granular Matter 10): on each side of the specimen a chain
   * of discs of equal radius, touching, from the bottom platen to the top one,
   * each tied to its neighbours by a contact bond that never breaks and
   * resists separation and shear but not compression (the chain shortens
   * with the specimen as a membrane wrinkles). The
   * confining pressure acts on the chain as on a polyline through the disc
   * centres: disc k gets the force sigma J (x_{k+1} - x_{k-1}) / 2, J the
   * quarter turn towards the specimen, with the end discs' outer neighbours
   * their mirror images in the platens, so that a straight chain carries
   * exactly sigma H. The end discs move with the platens along the axis and
   * are free across it; the chain bends and bulges with the specimen, so
   * shear bands form freely.
   *
   * What the test measures through it: the lateral stress is the load of the
   * specimen's particles on the chains (normal to the axis) over the height,
   * the specimen's area the polygon of the chains' inner edges and the
   * platens, and the axial stress the platens' load, which leaves out what
   * the chains carry (they shorten with the specimen and carry a little
   * axial load, as a latex membrane does: the lab's membrane correction).
   */
  class Membrane
  {
  public:
    /// The chains' discs by id, bottom to top; left (x below the centre) and right.
    std::vector<std::uint64_t> left, right;
    double                     radius   = 0;        ///< of the membrane discs [m]
    double                     pressure = 0;        ///< confining pressure [Pa]
    std::uint16_t              material = 0;        ///< the membrane discs' material
    std::size_t                bottom = 0, top = 0; ///< the platens' wall indices

    /**
     * Build the chains just outside the side faces x_left and x_right between
     * the platens' faces y_bottom and y_top (the disc radius is adjusted so
     * that a whole number of touching discs spans the height), join
     * neighbours by contact bonds of normal and shear stiffness
     * `link_stiffness`, and hold the end discs along the axis. Ids continue
     * from the largest id in the model.
     */
    static Membrane build(dem::Simulation<2> &sim, double x_left, double x_right, double y_bottom,
                          double y_top, double radius, std::uint16_t material, double link_stiffness,
                          double pressure, std::size_t bottom_platen, std::size_t top_platen);

    /// The chains of a restored model: the discs of the membrane material, by id.
    static Membrane recover(const dem::Simulation<2> &sim, std::uint16_t material, double pressure,
                            std::size_t bottom_platen, std::size_t top_platen);

    bool contains(const dem::Simulation<2> &sim, std::size_t i) const
    {
      return sim.particles.material[i] == material;
    }

    /// Add the pressure forces (a post-force hook).
    void apply_pressure(dem::Simulation<2> &sim) const;

    /// Move the end discs with the platens (an end-of-step hook, after the platens').
    void follow_platens(dem::Simulation<2> &sim) const;

    /// Mean x of a chain's inner edge [m].
    double inner_edge(const dem::Simulation<2> &sim, bool right_side) const;
    /// Area of the specimen inside the chains' inner edges and the platens [m^2 per m].
    double area(const dem::Simulation<2> &sim) const;
    /// Mean load of the specimen's particles on the two chains normal to the axis [N per m].
    double lateral_load(const dem::Simulation<2> &sim) const;
    /// Mean axial load the chains pass to the two platens through their end
    /// discs [N per m] (what a latex membrane carries: the lab's membrane
    /// correction). The end discs move with the platens, so the platens' own
    /// load, the specimen's, leaves it out.
    double axial_load(const dem::Simulation<2> &sim) const;
    /// Particles of the specimen whose centre lies outside the polygon of the
    /// chains' centres and the platens (escaped through the membrane).
    std::size_t escaped(const dem::Simulation<2> &sim) const;
    /// Particles' positions by id.
    std::vector<dem::Vector<2>> positions_by_id(const dem::Simulation<2> &sim) const;

  private:
    mutable std::vector<std::size_t> index_of_id_; ///< apply_pressure()'s buffer
  };
} // namespace studies::compression
