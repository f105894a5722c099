#include <fem/mohr_coulomb.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace fem
{
  using namespace dealii;

  namespace
  {
    using Vec3 = std::array<double, 3>;

    double dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

    /// Elastic stiffness in principal space times v: lambda tr(v) 1 + 2 G v.
    Vec3 stiff(const Zone &z, const Vec3 &v)
    {
      const double t = z.lame_lambda() * (v[0] + v[1] + v[2]);
      return {t + 2 * z.shear_modulus() * v[0], t + 2 * z.shear_modulus() * v[1],
              t + 2 * z.shear_modulus() * v[2]};
    }

    /// Gradient of (s_i - s_j) + (s_i + s_j) sin(angle) for the pair i > j (s_i the larger).
    Vec3 pair_gradient(unsigned int larger, unsigned int smaller, double sin_angle)
    {
      Vec3 n{0, 0, 0};
      n[larger]  = 1 + sin_angle;
      n[smaller] = -(1 - sin_angle);
      return n;
    }
  } // namespace

  StressUpdate mohr_coulomb_update(const Stress &trial, const Zone &zone)
  {
    StressUpdate out;
    out.stress = trial;
    if (!zone.plastic)
      return out;

    const auto   eig = eigenvectors(trial, SymmetricTensorEigenvectorMethod::jacobi); // descending
    const Vec3   s_trial{eig[0].first, eig[1].first, eig[2].first};
    const double sin_phi = std::sin(zone.friction_angle * M_PI / 180);
    const double cos_phi = std::cos(zone.friction_angle * M_PI / 180);
    const double sin_psi = std::sin(zone.dilation_angle * M_PI / 180);
    const double c       = zone.cohesion;
    const double scale   = std::max({std::abs(s_trial[0]), std::abs(s_trial[2]), c, 1.0});
    const double tol     = 1e-12 * scale;

    auto yield = [&](const Vec3 &s, unsigned int i, unsigned int j) {
      return (s[i] - s[j]) + (s[i] + s[j]) * sin_phi - 2 * c * cos_phi;
    };
    auto         ordered = [&](const Vec3 &s) { return s[0] >= s[1] - tol && s[1] >= s[2] - tol; };
    const double apex    = sin_phi > 0 ? c * cos_phi / sin_phi : std::numeric_limits<double>::infinity();

    Vec3 s = s_trial;
    if (yield(s_trial, 0, 2) > tol)
      {
        out.plastic = true;
        // The face (s1, s3).
        const Vec3   nf = pair_gradient(0, 2, sin_phi), ng = pair_gradient(0, 2, sin_psi);
        const Vec3   dg = stiff(zone, ng);
        const double dl = yield(s_trial, 0, 2) / dot(nf, dg);
        for (unsigned int k = 0; k < 3; ++k)
          s[k] = s_trial[k] - dl * dg[k];
        out.surfaces = 1;
        if (!ordered(s) || s[0] > apex)
          {
            // An edge: s1 = s2 (the face return put s2 above s1) or s2 = s3.
            const bool   right = s[1] > s[0];
            const Vec3   nf_b  = right ? pair_gradient(1, 2, sin_phi) : pair_gradient(0, 1, sin_phi);
            const Vec3   ng_b  = right ? pair_gradient(1, 2, sin_psi) : pair_gradient(0, 1, sin_psi);
            const Vec3   dg_b  = stiff(zone, ng_b);
            const double f_a   = yield(s_trial, 0, 2);
            const double f_b   = right ? yield(s_trial, 1, 2) : yield(s_trial, 0, 1);
            const double a11 = dot(nf, dg), a12 = dot(nf, dg_b), a21 = dot(nf_b, dg), a22 = dot(nf_b, dg_b);
            const double det = a11 * a22 - a12 * a21;
            const double ga  = (f_a * a22 - a12 * f_b) / det;
            const double gb  = (a11 * f_b - a21 * f_a) / det;
            for (unsigned int k = 0; k < 3; ++k)
              s[k] = s_trial[k] - ga * dg[k] - gb * dg_b[k];
            out.surfaces = 2;
            if (ga < -tol || gb < -tol || s[0] > apex + tol || !ordered(s))
              {
                s            = {apex, apex, apex};
                out.surfaces = 3;
              }
          }
      }
    // Tension cutoff: each principal stress above the strength flows back
    // along its own direction.
    if (zone.tensile_strength >= 0)
      for (unsigned int k = 0; k < 3; ++k)
        if (s[k] > zone.tensile_strength)
          {
            Vec3 e{0, 0, 0};
            e[k]                = 1;
            const Vec3   de     = stiff(zone, e);
            const double excess = (s[k] - zone.tensile_strength) / de[k];
            for (unsigned int m = 0; m < 3; ++m)
              s[m] -= excess * de[m];
            s[k]         = zone.tensile_strength;
            out.plastic  = true;
            out.surfaces = std::max(out.surfaces, 1);
          }
    if (!out.plastic)
      return out;

    out.stress = Stress();
    for (unsigned int k = 0; k < 3; ++k)
      out.stress += s[k] * symmetrize(outer_product(eig[k].second, eig[k].second));
    // Plastic strain: what the elastic law does not explain, D^-1 (trial - s).
    const Stress released = trial - out.stress;
    const double g = zone.shear_modulus(), l = zone.lame_lambda();
    out.plastic_strain = (released - l / (3 * l + 2 * g) * trace(released) * unit_symmetric_tensor<3>()) /
                         (2 * g);
    return out;
  }

  template <int dim>
  SymmetricTensor<4, dim> mohr_coulomb_tangent(const Stress &start, const Stress &strain, const Zone &zone,
                                               const StressUpdate &update)
  {
    SymmetricTensor<4, dim> tangent;
    if (!update.plastic)
      {
        const double l = zone.lame_lambda(), g = zone.shear_modulus();
        tangent = l * outer_product(unit_symmetric_tensor<dim>(), unit_symmetric_tensor<dim>()) +
                  2 * g * identity_tensor<dim>();
        return tangent;
      }
    const double h = 1e-7 * std::max(strain.norm(), 1e-4);
    for (unsigned int k = 0; k < dim; ++k)
      for (unsigned int m = k; m < dim; ++m)
        {
          // Central differences: at an edge of the surface (a kink of the
          // update) they average the one-sided derivatives.
          Stress plus = strain, minus = strain;
          plus[k][m] += h;
          minus[k][m] -= h;
          const Stress ds = (mohr_coulomb_update(start + zone.elastic_stress(plus), zone).stress -
                             mohr_coulomb_update(start + zone.elastic_stress(minus), zone).stress) /
                            (2 * h);
          const double factor = k == m ? 1.0 : 0.5;
          for (unsigned int i = 0; i < dim; ++i)
            for (unsigned int j = i; j < dim; ++j)
              tangent[i][j][k][m] = factor * ds[i][j];
        }
    return tangent;
  }

  template SymmetricTensor<4, 2> mohr_coulomb_tangent<2>(const Stress &, const Stress &, const Zone &,
                                                         const StressUpdate &);
  template SymmetricTensor<4, 3> mohr_coulomb_tangent<3>(const Stress &, const Stress &, const Zone &,
                                                         const StressUpdate &);
} // namespace fem
