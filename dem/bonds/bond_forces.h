// The bond kernel: forces, moments and breakage of all bonds of a model.
#pragma once

#include <dem/bonds/bond_list.h>
#include <dem/core/particle_store.h>

#include <cstddef>
#include <vector>

namespace dem
{
  /// Sums over the bonds of one force evaluation.
  struct BondTotals
  {
    /// Elastic energy in the intact bonds after the step [J].
    double strain_energy = 0;
    /// Strain energy released by the bonds that broke in this step [J].
    double released_energy = 0;
    /// Sum of |force| of the intact bonds, and their number.
    double      force_sum = 0;
    std::size_t n_loaded  = 0;
    /// Bonds that broke in this step.
    std::size_t n_broken = 0;

    BondTotals &operator+=(const BondTotals &o)
    {
      strain_energy += o.strain_energy;
      released_energy += o.released_energy;
      force_sum += o.force_sum;
      n_loaded += o.n_loaded;
      n_broken += o.n_broken;
      return *this;
    }
  };

  /**
   * Update every intact bond from the relative motion of its two particles
   * during the step (mid-step velocities and spins times dt), check its
   * strength, and fill bonds.force, moment_i, moment_j.
   *
   * Parallel bond (R, A, I, J of the bond; n from i to j; DESIGN.md section 3;
   * Itasca PFC 6/7 documentation, "Linear Parallel Bond Model", force-
   * displacement law and strength criteria):
   *   F_n += pb_kn A du_n (tension positive, du_n the separation increment),
   *   F_s  = F_s rotated into the tangent plane + pb_ks A du_s,
   *   M_b  = M_b (3D: rotated into the tangent plane) + pb_kn I dtheta_b,
   *   M_t += pb_ks J dtheta_t (3D),
   * stored as the force and moment on i. sigma = F_n/A + mcf |M_b| R/I,
   * tau = |F_s|/A + mcf |M_t| R/J; it breaks in tension if sigma > pb_ten,
   * otherwise in shear if tau > pb_coh - (F_n/A) tan(pb_fa).
   *
   * Contact bond: the linear springs of the pair without slip and with
   * tension, F_n = k_n (u_ref - u_n) (tension positive; u_n the overlap),
   * incremental F_s; it breaks in tension if F_n > the normal strength,
   * otherwise in shear if |F_s| > the shear strength.
   *
   * A bond that breaks gets state bond_state::breaking and mode tension or
   * shear, keeps its state at failure, and gives no force in this step (PFC
   * removes a broken bond with its force), except that a contact bond broken
   * in shear while the particles overlap becomes the ordinary contact at
   * once: in this step it gives the linear normal force k_n u_n and its shear
   * force, which the contact carries on from the next step (it then slips if
   * that is above the friction limit). The energy of the bond less what the
   * contact keeps is returned as released_energy (what the contact keeps is
   * counted in strain_energy for this step).
   *
   * Contact bonds and the contact law: while a contact bond is intact, the
   * contact of its pair is flagged (ContactList::bonded) and skipped by the
   * contact law, and this kernel gives the pair's whole force. So the contact
   * kernels stay as they are (one byte test per contact), the bonded pair has
   * one state (the bond's) instead of two that must agree, and the bond keeps
   * acting when the pair leaves the neighbour list. At breakage the Simulation
   * clears the flag and hands the shear force to the contact's history.
   *
   * Deterministic: fixed blocks, each bond written by one thread.
   */
  template <int dim>
  BondTotals compute_bond_forces(const ParticleStore<dim> &particles, BondList<dim> &bonds, double dt);

  /**
   * Add the stiffness of the intact bonds to each particle's translational and
   * rotational stiffness (time-step estimate): parallel bonds
   * k_tran = (pb_kn + pb_ks) A, k_rot = pb_ks A l^2 + pb_kn I + pb_ks J
   * (l the lever arm from the particle's centre to the contact point);
   * contact bonds k_tran = k_n + k_s, k_rot = k_s l^2.
   */
  template <int dim>
  void add_bond_stiffness(const ParticleStore<dim> &particles, const BondList<dim> &bonds,
                          std::vector<double> &k_translation, std::vector<double> &k_rotation);
} // namespace dem
