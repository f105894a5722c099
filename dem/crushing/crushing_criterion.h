// When a grain crushes: its stress from the contact forces against a strength
// with Weibull's size effect (docs/breakage.md).
#pragma once

#include <dem/simulation.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace dem
{
  /// A symmetric dim x dim stress tensor [Pa].
  template <int dim>
  using StressTensor = Eigen::Matrix<double, dim, dim>;

  /**
   * A failure criterion for single grains, for fragment replacement.
   *
   * The strength of a grain of diameter d is drawn once from Weibull's
   * distribution with McDowell and Bolton's size effect (McDowell & Bolton
   * 1998, Geotechnique 48(5), 667-679; as used by McDowell & de Bono 2013,
   * Geotechnique 63(11), 895-908): the survival probability under stress
   * sigma is P_s = exp(-(d/d_0)^e (sigma/sigma_0)^m), so with a uniform
   * variate U in (0, 1) per grain,
   *   strength = sigma_0 (d/d_0)^(-e/m) (-ln U)^(1/m),
   * e = 3 (volume) for spheres; 37 % of the grains of size d_0 survive sigma_0.
   * U comes from the grain's id and the seed: the same grain has the same
   * strength whatever the order or thread count; fragments, with new ids,
   * draw their own. m = 0 means no scatter and no size effect: sigma_0.
   */
  struct CrushingCriterion
  {
    /// Which stress of a grain is compared with its strength.
    enum class Measure
    {
      /// sigma = F_max / d^2 (3D) or F_max / (d t), t = 1 (2D), F_max the largest
      /// contact force on the grain (McDowell & Bolton 1998).
      max_contact_force,
      /// The octahedral shear stress of the grain's average stress tensor,
      /// q = sqrt(s:s / 3) = 1/3 sqrt((s1-s2)^2 + (s2-s3)^2 + (s3-s1)^2) (3D;
      /// McDowell & de Bono 2013); in 2D the largest in-plane shear stress
      /// (sigma_1 - sigma_2)/2.
      octahedral_shear
    };
    Measure measure = Measure::max_contact_force;
    /// sigma_0: the characteristic strength of grains of diameter d_0 [Pa].
    double strength = 0;
    /// d_0 [m].
    double reference_diameter = 1e-3;
    /// Weibull modulus m (0: no scatter, no size effect).
    double weibull_modulus = 0;
    /// e: the exponent of d/d_0 in the survival probability (3: by volume).
    double size_exponent = 3;
    /// Grains of this diameter or smaller never crush (comminution limit) [m].
    double minimum_diameter = 0;
    /// The seed of the grains' strengths.
    std::uint64_t seed = 0;
  };

  /// The strength of the grain of diameter `diameter` and id `id` [Pa].
  double grain_strength(const CrushingCriterion &criterion, double diameter, std::uint64_t id);

  /**
   * The average stress of each particle from the forces of its touching
   * contacts with particles and walls at the last step,
   *   sigma = -(1/V) sum_c (x_c - x_p) (x) f_c, symmetrised,
   * compression positive (DESIGN.md section 3), x_c the middle of the overlap
   * for particle contacts and the wall contact point; V the disc area (unit
   * thickness) or sphere volume. Bond forces are not included.
   */
  template <int dim>
  std::vector<StressTensor<dim>> particle_stresses(const Simulation<dim> &sim);

  /// The magnitude of the largest touching contact force on each particle [N].
  template <int dim>
  std::vector<double> max_contact_forces(const Simulation<dim> &sim);

  /// Each particle's stress in the criterion's measure [Pa].
  template <int dim>
  std::vector<double> characteristic_stresses(const Simulation<dim> &sim, CrushingCriterion::Measure measure);

  /// The free particles (not pebbles) whose characteristic stress reaches their
  /// strength and whose diameter is above the minimum, in order of their ids.
  template <int dim>
  std::vector<std::size_t> particles_to_crush(const Simulation<dim> &sim, const CrushingCriterion &criterion);

  /// The direction of the smallest principal stress of each listed particle
  /// (the x axis for an unloaded one): two fragments split along it.
  template <int dim>
  std::vector<Vector<dim>> minor_principal_directions(const Simulation<dim>          &sim,
                                                      const std::vector<std::size_t> &indices);

  /// Replace the particles that pass `criterion` by `n_fragments` fragments
  /// each (Simulation::replace_by_fragments), the first fragment along the
  /// minor principal direction. Returns the number of particles crushed.
  /// Meant between steps, e.g. as an end_of_step hook.
  template <int dim>
  std::size_t crush_particles(Simulation<dim> &sim, const CrushingCriterion &criterion,
                              unsigned int n_fragments = 2);
} // namespace dem
