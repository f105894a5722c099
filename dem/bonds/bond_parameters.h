// What a user gives to install bonds: the bond parameters (PFC names) and the
// choice of the bonded pairs.
#pragma once

#include <dem/core/particle_store.h>
#include <dem/generate/random_stream.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

namespace dem
{
  /**
   * A strength that is the same for every bond (standard_deviation = 0) or
   * drawn per bond from a normal distribution truncated at zero (a negative
   * draw is drawn again).
   */
  struct StrengthDistribution
  {
    double mean               = 0;
    double standard_deviation = 0;
  };

  /// One strength from `s`; draws from `stream` only if s.standard_deviation > 0.
  inline double draw_strength(const StrengthDistribution &s, RandomStream &stream)
  {
    if (!(s.standard_deviation > 0))
      return s.mean;
    for (int attempt = 0; attempt < 1000; ++attempt)
      {
        const double x = s.mean + s.standard_deviation * stream.normal();
        if (x >= 0)
          return x;
      }
    return 0.0; // a mean far below zero: practically every draw is negative
  }

  /**
   * Parallel bond parameters in the PFC 5+ names (Itasca PFC 6/7
   * documentation, "Linear Parallel Bond Model"; Potyondy and Cundall 2004,
   * Int. J. Rock Mech. Min. Sci. 41). The bond is a cement disc of radius
   * R = pb_rmul min(R_i, R_j) (2D: a 2R x 1 m rectangle) on the contact plane,
   * a bed of normal and shear springs pb_kn, pb_ks per unit area.
   */
  struct ParallelBondParameters
  {
    /// pb_kn: normal stiffness per unit area [Pa/m].
    double normal_stiffness = 0;
    /// pb_ks: shear stiffness per unit area [Pa/m].
    double shear_stiffness = 0;
    /**
     * pb_emod: if > 0, the deformability method replaces the two stiffnesses
     * above per bond: pb_kn = pb_emod / (R_i + R_j), pb_ks = pb_kn / pb_kratio
     * (see parallel_bond_stiffness_from_modulus()) [Pa].
     */
    double effective_modulus = 0;
    /// pb_kratio: pb_kn / pb_ks for the deformability method [-].
    double stiffness_ratio = 1;
    /// pb_ten: tensile strength [Pa].
    StrengthDistribution tensile_strength;
    /// pb_coh: cohesion [Pa].
    StrengthDistribution cohesion;
    /// pb_fa: friction angle of the shear strength [deg].
    double friction_angle = 0;
    /// pb_rmul: radius multiplier [-].
    double radius_multiplier = 1;
    /// pb_mcf: moment contribution factor in [0, 1] [-].
    double moment_contribution = 1;
    /// Seed of the strength draws.
    std::uint64_t seed = 1;

    /**
     * The PFC 3/4 dialect: normal and shear strengths pb_nstren, pb_sstren
     * [Pa]. A bond breaks when sigma > pb_nstren or tau > pb_sstren; that is
     * the PFC 5 rule with pb_ten = pb_nstren, pb_coh = pb_sstren and pb_fa = 0.
     */
    static ParallelBondParameters from_normal_and_shear_strength(const double pb_kn, const double pb_ks,
                                                                 const StrengthDistribution &pb_nstren,
                                                                 const StrengthDistribution &pb_sstren,
                                                                 const double                pb_rmul = 1,
                                                                 const double                pb_mcf  = 1)
    {
      ParallelBondParameters p;
      p.normal_stiffness    = pb_kn;
      p.shear_stiffness     = pb_ks;
      p.tensile_strength    = pb_nstren;
      p.cohesion            = pb_sstren;
      p.friction_angle      = 0;
      p.radius_multiplier   = pb_rmul;
      p.moment_contribution = pb_mcf;
      return p;
    }

    /// Throw std::invalid_argument naming the first bad parameter.
    void check() const
    {
      auto fail = [](const std::string &what) { throw std::invalid_argument("parallel bond: " + what); };
      if (effective_modulus > 0)
        {
          if (!(stiffness_ratio > 0))
            fail("pb_kratio must be > 0");
        }
      else if (!(normal_stiffness > 0) || !(shear_stiffness > 0))
        fail("pb_kn and pb_ks must be > 0 (or give pb_emod > 0)");
      if (!(tensile_strength.mean >= 0) || !(cohesion.mean >= 0) ||
          !(tensile_strength.standard_deviation >= 0) || !(cohesion.standard_deviation >= 0))
        fail("pb_ten and pb_coh (mean and standard deviation) must be >= 0");
      if (!(friction_angle >= 0 && friction_angle < 90))
        fail("pb_fa must be in [0, 90) degrees");
      if (!(radius_multiplier > 0))
        fail("pb_rmul must be > 0");
      if (!(moment_contribution >= 0 && moment_contribution <= 1))
        fail("pb_mcf must be in [0, 1]");
    }
  };

  /**
   * The PFC deformability shortcut for a parallel bond between radii r_i and
   * r_j: pb_kn = E* / L with L = R_i + R_j, pb_ks = pb_kn / kappa*
   * (Itasca PFC 6/7 documentation, "Linear Parallel Bond Model", section
   * "Deformability"; the same formula in 2D, where the bond has unit
   * thickness). Returns {pb_kn, pb_ks} [Pa/m].
   */
  inline std::pair<double, double> parallel_bond_stiffness_from_modulus(const double effective_modulus,
                                                                        const double stiffness_ratio,
                                                                        const double r_i, const double r_j)
  {
    const double kn = effective_modulus / (r_i + r_j);
    return {kn, kn / stiffness_ratio};
  }

  /**
   * Contact bond parameters (PFC `linearcbond`): strengths as forces
   * (cb_tenf, cb_shearf). The bond's springs are those of the linear contact
   * of the pair (k_n, k_s of the contact law, taken at installation).
   */
  struct ContactBondParameters
  {
    /// cb_tenf: normal (tensile) strength [N].
    StrengthDistribution normal_strength;
    /// cb_shearf: shear strength [N].
    StrengthDistribution shear_strength;
    /// The bond's normal and shear stiffness [N/m]; 0 (the default): those of
    /// the pair's linear contact. A bonded chain (a membrane) may be softer
    /// along itself than its particles are against others.
    double normal_stiffness = 0, shear_stiffness = 0;
    /// The normal spring's stiffness in compression [N/m]; < 0 (the default):
    /// the normal stiffness; 0: a tie that resists separation only.
    double compression_stiffness = -1;
    /// Seed of the strength draws.
    std::uint64_t seed = 1;

    void check() const
    {
      if (!(normal_strength.mean >= 0) || !(shear_strength.mean >= 0) ||
          !(normal_strength.standard_deviation >= 0) || !(shear_strength.standard_deviation >= 0))
        throw std::invalid_argument("contact bond: the strengths (mean and standard deviation) must be >= 0");
      if (!(normal_stiffness >= 0) || !(shear_stiffness >= 0))
        throw std::invalid_argument("contact bond: the stiffnesses must be >= 0");
    }
  };

  /**
   * Which pairs get a bond: every pair whose surface gap
   * g = |x_j - x_i| - R_i - R_j satisfies g <= gap + gap_ratio min(R_i, R_j)
   * (the defaults bond touching pairs only, g <= 0), and whose two particles
   * both pass `filter` (none: all particles). A pair that already has an
   * intact bond is skipped.
   */
  template <int dim>
  struct BondSelection
  {
    /// Absolute gap tolerance [m].
    double gap = 0;
    /// Gap tolerance relative to the smaller radius [-].
    double gap_ratio = 0;
    /// Both particles must pass (particles, local index); empty: all pass.
    std::function<bool(const ParticleStore<dim> &, std::size_t)> filter;
    /// The pair must pass (particles, local indices i, j); empty: all pass.
    std::function<bool(const ParticleStore<dim> &, std::size_t, std::size_t)> pair_filter;

    /// Pairs within `group` (both particles have bit `group` set in `groups`).
    static BondSelection in_group(const unsigned int group)
    {
      BondSelection s;
      s.filter = [group](const ParticleStore<dim> &p, const std::size_t i) {
        return (p.groups[i] >> group) & 1u;
      };
      return s;
    }
  };
} // namespace dem
