// Closed-form solutions the far field is checked against (and the studies
// compare with). Tension positive.
#pragma once

#include <cmath>
#include <complex>
#include <vector>

namespace fem::closed_form
{
  /// Stress (polar components) and excavation displacement around a circular
  /// opening of radius a in an infinite plate in plane strain, under the far
  /// stresses s_x and s_y (Kirsch 1898; e.g. Jaeger, Cook and Zimmerman,
  /// Fundamentals of Rock Mechanics, 4th ed., 2007, section 8.4). The angle
  /// theta is measured from the x axis.
  struct Kirsch
  {
    double a, s_x, s_y, shear_modulus, poisson_ratio;

    double mean() const { return (s_x + s_y) / 2; }
    double half_difference() const { return (s_x - s_y) / 2; }

    double radial_stress(double r, double theta) const
    {
      const double q = a * a / (r * r);
      return mean() * (1 - q) + half_difference() * (1 - 4 * q + 3 * q * q) * std::cos(2 * theta);
    }
    double hoop_stress(double r, double theta) const
    {
      const double q = a * a / (r * r);
      return mean() * (1 + q) - half_difference() * (1 + 3 * q * q) * std::cos(2 * theta);
    }
    double shear_stress(double r, double theta) const
    {
      const double q = a * a / (r * r);
      return -half_difference() * (1 + 2 * q - 3 * q * q) * std::sin(2 * theta);
    }
    /// Displacement caused by the excavation (the total minus that of the
    /// plate without the opening under the same far stresses).
    double radial_displacement(double r, double theta) const
    {
      const double q = a * a / (r * r);
      return a * a / (4 * shear_modulus * r) *
             ((s_x + s_y) + (s_x - s_y) * (4 * (1 - poisson_ratio) - q) * std::cos(2 * theta));
    }
    double hoop_displacement(double r, double theta) const
    {
      const double q = a * a / (r * r);
      return -a * a / (4 * shear_modulus * r) * (s_x - s_y) * (2 * (1 - 2 * poisson_ratio) + q) *
             std::sin(2 * theta);
    }
  };

  /// Surface motion over incident motion of a uniform elastic layer
  /// (thickness h, shear wave speed v_s, density rho, hysteretic damping
  /// ratio xi) on an elastic half-space (rho_r, v_r) for vertically incident
  /// S waves: 2 / (cos(k* h) + i alpha* sin(k* h)), k* = omega / v*,
  /// v* = v_s sqrt(1 + 2 i xi), alpha* = rho v* / (rho_r v_r) (Kramer,
  /// Geotechnical Earthquake Engineering, 1996, section 7.2.1). At rest
  /// (omega = 0) it is 2: the free surface doubles the incident wave.
  inline std::complex<double> layer_on_half_space(double frequency, double h, double v_s, double rho,
                                                  double xi, double v_r, double rho_r)
  {
    const std::complex<double> i(0, 1);
    const std::complex<double> v     = v_s * std::sqrt(1.0 + 2.0 * i * xi);
    const std::complex<double> k     = 2 * M_PI * frequency / v;
    const std::complex<double> alpha = rho * v / (rho_r * v_r);
    return 2.0 / (std::cos(k * h) + i * alpha * std::sin(k * h));
  }

  /// A horizontal soil layer for the transfer function of layered ground.
  struct Layer
  {
    double thickness, shear_wave_speed, density, damping_ratio = 0;
  };

  /// Surface motion over incident motion of horizontal layers (`layers` from
  /// the surface down) on an elastic half-space (rho_r, v_r) for vertically
  /// incident S waves, by the transfer matrices of the up- and downgoing
  /// waves in each layer (Kramer 1996, section 7.2.1.5): with the free
  /// surface A_1 = B_1 = 1,
  ///   A_{m+1} = ((1 + a_m) A_m e^{i k_m h_m} + (1 - a_m) B_m e^{-i k_m h_m}) / 2,
  ///   B_{m+1} = ((1 - a_m) A_m e^{i k_m h_m} + (1 + a_m) B_m e^{-i k_m h_m}) / 2,
  /// a_m = rho_m v*_m / (rho_{m+1} v*_{m+1}), and the ratio is 2 / A_{N+1}.
  /// One layer gives layer_on_half_space.
  inline std::complex<double> layers_on_half_space(double frequency, const std::vector<Layer> &layers,
                                                   double v_r, double rho_r)
  {
    const std::complex<double> i(0, 1);
    std::complex<double>       A = 1, B = 1;
    for (std::size_t m = 0; m < layers.size(); ++m)
      {
        const Layer               &l = layers[m];
        const std::complex<double> v = l.shear_wave_speed * std::sqrt(1.0 + 2.0 * i * l.damping_ratio);
        const std::complex<double> k = 2 * M_PI * frequency / v;
        std::complex<double>       impedance_below = rho_r * v_r;
        if (m + 1 < layers.size())
          impedance_below = layers[m + 1].density * layers[m + 1].shear_wave_speed *
                            std::sqrt(1.0 + 2.0 * i * layers[m + 1].damping_ratio);
        const std::complex<double> a    = l.density * v / impedance_below;
        const std::complex<double> up   = A * std::exp(i * k * l.thickness);
        const std::complex<double> down = B * std::exp(-i * k * l.thickness);
        A                               = 0.5 * ((1.0 + a) * up + (1.0 - a) * down);
        B                               = 0.5 * ((1.0 - a) * up + (1.0 + a) * down);
      }
    return 2.0 / A;
  }
} // namespace fem::closed_form
