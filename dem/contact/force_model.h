// The contact-force kernels, one instantiation per contact law.
#pragma once

#include <dem/core/contact_list.h>
#include <dem/core/material.h>
#include <dem/core/particle_store.h>
#include <dem/walls/wall.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace dem
{
  /// Sums over the contacts of one force evaluation.
  struct ContactTotals
  {
    /// Elastic energy in the contact springs now [J].
    double strain_energy = 0;
    /// Dissipated during this step by slip and by dashpots [J].
    double slip_dissipation    = 0;
    double dashpot_dissipation = 0;
    /// Sum of contact force magnitudes, and the number of touching contacts.
    double      force_sum  = 0;
    std::size_t n_touching = 0;
    /// Work of the walls on the particles during this step [J] (wall
    /// contacts, with energies; 0 otherwise).
    double wall_work = 0;

    ContactTotals &operator+=(const ContactTotals &o)
    {
      wall_work += o.wall_work;
      strain_energy += o.strain_energy;
      slip_dissipation += o.slip_dissipation;
      dashpot_dissipation += o.dashpot_dissipation;
      force_sum += o.force_sum;
      n_touching += o.n_touching;
      return *this;
    }
  };

  /**
   * Contact forces for one contact law. The kernels loop over all contacts of a
   * list; the law is a compile-time policy, so the only virtual call is the one
   * per kernel launch.
   */
  template <int dim>
  class ForceModel
  {
  public:
    virtual ~ForceModel() = default;

    /// Name of the contact law.
    virtual const char *law_name() const = 0;

    /// True if the law carries a rolling moment per contact (the contact lists
    /// then keep its history).
    virtual bool rolling() const = 0;

    /// Forces of all particle pairs, summed into each particle's `force_sum`
    /// and `moment_sum` (of one entry per row of the pair list; cleared
    /// first) in the order of ContactList's blocks (the same bits for any
    /// thread count), and into `contacts.force` if it records them;
    /// updates the shear history and the touching flags. With `energies` false
    /// the totals' strain energy and dissipations are left 0 (the forces, the
    /// history, the force sum and the count of touching contacts are the same
    /// to the bit). With `gravity`, each particle's weight m g is added to its
    /// force sum after its last pair term, while the sum is still in cache
    /// (pebbles of clumps get none: gravity acts on their clump); the sums are
    /// then those without it plus m g, to the bit.
    virtual ContactTotals particle_contacts(const ParticleStore<dim> &particles, ContactList<dim> &contacts,
                                            double dt, bool energies, std::vector<Vector<dim>> &force_sum,
                                            std::vector<Rotation<dim>> &moment_sum,
                                            const Vector<dim>          *gravity = nullptr) const = 0;

    /// Forces of all particle-wall contacts: stored in `contacts.force`,
    /// `contacts.contact_point` and `contacts.normal_stiffness`, added to each
    /// particle's `force_sum` and `moment_sum` after what these hold (in list
    /// order), and summed per wall into its load (force, moment, radial_load,
    /// normal_stiffness and n_contacts, set anew). The contacts go by the
    /// blocks of the pair kernel (contacts.block_start, aligned with
    /// pairs.block_start): thread t takes those of its share's particles
    /// (pairs.thread_shares()), and the walls' loads are summed block by
    /// block in block order, the same bits for any thread count. `energies`
    /// as for particle_contacts(); with it, the totals' wall_work is the work
    /// of the walls on the particles over the step.
    virtual ContactTotals wall_contacts(const ParticleStore<dim> &particles, std::vector<Wall<dim>> &walls,
                                        WallContactList<dim> &contacts, const ContactList<dim> &pairs,
                                        double dt, bool energies, std::vector<Vector<dim>> &force_sum,
                                        std::vector<Rotation<dim>> &moment_sum) const = 0;

    /// Add each particle's translational and rotational contact stiffness to
    /// k_translation and k_rotation (time-step estimate): tangent stiffness of its
    /// touching contacts, reference stiffness of the neighbour-list pairs and wall
    /// candidates that may touch before the next rebuild.
    virtual void add_contact_stiffness(const ParticleStore<dim> &particles, const ContactList<dim> &contacts,
                                       const std::vector<Wall<dim>> &walls,
                                       const WallContactList<dim>   &wall_contacts,
                                       std::vector<double>          &k_translation,
                                       std::vector<double>          &k_rotation) const = 0;

    /// Normal and shear stiffness {k_n, k_s} [N/m] of the linear springs of a
    /// contact between particles of materials a and b and radii r_a, r_b (what
    /// a contact bond uses); throws std::invalid_argument for a law without
    /// linear springs.
    virtual std::pair<double, double> linear_stiffness(std::uint16_t a, std::uint16_t b, double r_a,
                                                       double r_b) const = 0;

    /// Normal plus shear stiffness assumed for a contact between materials a and b
    /// (b a wall material if `b_is_wall`) before any contact exists.
    virtual double reference_stiffness(std::uint16_t a, std::uint16_t b, double r_a, double r_b,
                                       bool b_is_wall) const = 0;

    /// Throw std::invalid_argument, naming the materials, if a pair of particle
    /// materials or of a particle and a wall material cannot be combined.
    virtual void check_pairs(const std::vector<std::uint16_t> &particle_materials,
                             const std::vector<std::uint16_t> &wall_materials) const = 0;
  };

  /// The instruction sets whose contact-force kernels this program has and
  /// this processor can run, fastest first: "native" (a DEMFEM_NATIVE build:
  /// compiled for the build machine), "avx512" (x86-64-v4), "avx2"
  /// (x86-64-v3), "baseline" (any x86-64). All give the same bits.
  std::vector<std::string> kernel_variants_available();

  /// The kernels make_force_model() uses: those named by the environment
  /// variable DEMFEM_KERNELS if it is set (std::invalid_argument if it names
  /// none of the above, or kernels this processor cannot run), else the
  /// fastest of kernel_variants_available().
  std::string kernel_variant();

  /// Use the kernels `name` (one of kernel_variants_available(); "" for the
  /// default) in the force models made from now on; throws
  /// std::invalid_argument for an unknown name or kernels this processor
  /// cannot run.
  void set_kernel_variant(const std::string &name);

  /// The force model of the law named `law` (one of contact_law_names()) for a
  /// material table, with the kernels of kernel_variant(); throws
  /// std::invalid_argument for an unknown law or inconsistent materials.
  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_force_model(const std::string           &law,
                                                    const std::vector<Material> &materials);
} // namespace dem
