// Tests of the particle-pair kernel of dem/contact/force_model.cc, whose loop
// over the pairs is written without branches (for vector instructions): each
// pair's force, new shear history, touching flag and energies equal those of
// the law's own evaluate() (the one-contact form the wall kernel uses), and
// the particles' sums equal the pairs' forces with their lever arms. A random
// cloud of overlapping particles of two materials, with random velocities,
// spins and shear histories (some large enough to slip, some zero), fixed
// particles and bonded pairs; linear (stiffness and deformability methods)
// and Hertz, in 2D and 3D, with and without the energy terms.
#include <dem/contact/contact_laws.h>
#include <dem/contact/force_model.h>
#include <dem/core/contact_list.h>
#include <dem/core/particle_store.h>
#include <dem/search/neighbour_search.h>

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace dem;

namespace
{
  struct Linear
  {
    using Law = LinearLaw;
    static Material material(const int which, const bool deformability)
    {
      Material m;
      m.name     = "m" + std::to_string(which);
      m.density  = which ? 2000 : 2630;
      m.friction = which ? 0.3 : 0.5;
      m.contact.set("normal stiffness", which ? 3e5 : 1e5);
      m.contact.set("shear stiffness", which ? 1e5 : 7e4);
      if (deformability)
        {
          m.contact.set("effective modulus", which ? 5e7 : 1e8);
          m.contact.set("stiffness ratio", which ? 2.0 : 1.5);
        }
      m.contact.set("normal damping ratio", which ? 0.3 : 0.2);
      m.contact.set("shear damping ratio", which ? 0.0 : 0.1);
      m.contact.fill_defaults(Law::entries());
      return m;
    }
  };

  struct Hertz
  {
    using Law = HertzLaw;
    static Material material(const int which, bool)
    {
      Material m;
      m.name     = "m" + std::to_string(which);
      m.density  = which ? 2000 : 2630;
      m.friction = which ? 0.3 : 0.5;
      m.contact.set("shear modulus", which ? 2e7 : 2.69e7);
      m.contact.set("poisson ratio", which ? 0.25 : 0.3);
      m.contact.set("normal damping ratio", which ? 0.3 : 0.2);
      m.contact.set("shear damping ratio", which ? 0.0 : 0.1);
      m.contact.fill_defaults(Law::entries());
      return m;
    }
  };

  /// Relative difference of two numbers on the scale `scale`.
  double off(const double a, const double b, const double scale) { return std::abs(a - b) / scale; }

  template <int dim, typename L>
  void check_kernel(const bool deformability, const bool energies, const unsigned seed)
  {
    using Law = typename L::Law;
    const std::vector<Material> materials{L::material(0, deformability), L::material(1, deformability)};
    const auto                  model = make_force_model<dim>(Law::name, materials);

    // A cloud dense enough that most candidate pairs overlap, some deeply.
    std::mt19937                           rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::size_t                      n   = dim == 2 ? 1600 : 1500;
    const double                           box = dim == 2 ? 0.060 : 0.0115;
    ParticleStore<dim>                     p;
    for (std::size_t i = 0; i < n; ++i)
      {
        Vector<dim> x;
        for (int a = 0; a < dim; ++a)
          x[a] = box * unit(rng);
        const std::uint16_t mat = unit(rng) < 0.3 ? 1 : 0;
        p.add(x, 1e-3 * (0.8 + 0.4 * unit(rng)), materials[mat].density, mat, i);
        for (int a = 0; a < dim; ++a)
          p.velocity[i][a] = 0.2 * (unit(rng) - 0.5);
        for (int a = 0; a < n_rotations<dim>; ++a)
          p.spin[i][a] = 100.0 * (unit(rng) - 0.5);
        if (unit(rng) < 0.05) // fixed in translation: infinitely heavy in a contact
          p.fixity[i] = dim == 2 ? 0x3 : 0x7;
      }
    // In cell order, as a Simulation puts them: partners close in index, so
    // that the kernel cuts the list into several blocks.
    p.permute(NeighbourSearch<dim>::cell_order(p.position, p.radius, 2e-4));
    PairIndex            index;
    NeighbourSearch<dim> search;
    search.build(p.position, p.radius, 2e-4, index);
    ContactList<dim> c;
    c.adopt(std::move(index), {}, n);
    ASSERT_GT(c.size(), 2 * n);
    std::size_t n_slip_scale = 0;
    for (std::size_t k = 0; k < c.size(); ++k)
      {
        const double u = unit(rng);
        if (u < 0.1)
          continue; // a new contact: no history
        Vector<dim> s;
        for (int a = 0; a < dim; ++a)
          s[a] = unit(rng) - 0.5;
        // Up to 200 N: above the Coulomb limit of most contacts.
        c.shear_force[k] = (u < 0.5 ? 200.0 : 0.02) * s;
        n_slip_scale += u < 0.5;
        c.touching[k] = 1;
        c.bonded[k]   = unit(rng) < 0.05;
      }
    const auto history = c.shear_force;
    const auto bonded  = c.bonded;
    for (std::size_t i = 3; i < n; i += 17)
      p.clump[i] = 0; // pebbles of a clump: no weight of their own
    const ContactList<dim> c_start = c;

    const double               dt = 1e-6;
    std::vector<Vector<dim>>   force_sum(n, Vector<dim>::Constant(7.0)); // the kernel clears them
    std::vector<Rotation<dim>> moment_sum(n, Rotation<dim>::Constant(7.0));
    const ContactTotals        t = model->particle_contacts(p, c, dt, energies, force_sum, moment_sum);

    // The reference: evaluate() on each pair, the kinematics as the law's
    // documentation gives them (contact point mid-overlap).
    std::vector<Vector<dim>>   f_ref(n, Vector<dim>::Zero());
    std::vector<Rotation<dim>> m_ref(n, Rotation<dim>::Zero());
    ContactTotals              ref;
    std::size_t                n_bonded_touching = 0;
    double                     f_scale           = 0;
    for (std::size_t k = 0; k < c.size(); ++k)
      {
        const std::uint32_t i = c.pairs.row_of[k], j = c.pairs.column[k];
        const Vector<dim>   d    = p.position[j] - p.position[i];
        const double        dist = d.norm(), reach = p.radius[i] + p.radius[j];
        const bool          within = dist < reach;
        EXPECT_EQ(c.touching[k], within ? 1 : 0) << "pair " << k;
        if (!within || bonded[k])
          {
            n_bonded_touching += within;
            EXPECT_EQ(c.shear_force[k], Vector<dim>::Zero()) << "pair " << k;
            EXPECT_EQ(c.force[k], Vector<dim>::Zero()) << "pair " << k;
            continue;
          }
        ContactInput<dim> in;
        in.normal             = d / dist;
        in.overlap            = reach - dist;
        in.radius_i           = p.radius[i];
        in.radius_j           = p.radius[j];
        in.dt                 = dt;
        const double      l_i = p.radius[i] - 0.5 * in.overlap, l_j = p.radius[j] - 0.5 * in.overlap;
        const Vector<dim> v_i = p.velocity[i] +
                                Dimension<dim>::cross(p.spin[i], Vector<dim>(l_i * in.normal));
        const Vector<dim> v_j = p.velocity[j] +
                                Dimension<dim>::cross(p.spin[j], Vector<dim>(-l_j * in.normal));
        in.relative_velocity = v_j - v_i;
        const auto m_of      = [&](std::uint32_t b) {
          return p.fixity[b] ? std::numeric_limits<double>::infinity() : p.mass[b];
        };
        const double m_a = m_of(i), m_b = m_of(j);
        in.effective_mass  = std::isinf(m_a) && std::isinf(m_b)
                                 ? p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j])
                             : std::isinf(m_a) ? m_b
                             : std::isinf(m_b) ? m_a
                                               : m_a * m_b / (m_a + m_b);
        const auto  params = Law::combine(materials[p.material[i]], materials[p.material[j]], false);
        Vector<dim> shear  = history[k];
        const auto  out    = Law::evaluate(params, in, shear);
        // On the scale of the contact's forces (its dashpot and spring may
        // nearly cancel).
        const double scale = std::max({out.force_on_i.norm(), out.force_magnitude, 1e-3});
        f_scale            = std::max(f_scale, scale);
        for (int a = 0; a < dim; ++a)
          {
            // (The relative velocity is summed in another order here: a
            // few 1e-13 of the scale where its terms nearly cancel.)
            EXPECT_LT(off(c.force[k][a], out.force_on_i[a], scale), 1e-10) << "pair " << k;
            EXPECT_LT(off(c.shear_force[k][a], shear[a], scale), 1e-10) << "pair " << k;
          }
        const Rotation<dim> nxf = Dimension<dim>::cross(in.normal, out.force_on_i);
        f_ref[i] += out.force_on_i;
        f_ref[j] -= out.force_on_i;
        m_ref[i] += l_i * nxf;
        m_ref[j] += l_j * nxf;
        ref.strain_energy += out.strain_energy;
        ref.slip_dissipation += out.slip_dissipation;
        ref.dashpot_dissipation += out.dashpot_dissipation;
        ref.force_sum += out.force_magnitude;
        ++ref.n_touching;
      }
    EXPECT_GT(ref.n_touching, n);          // most candidates touch
    EXPECT_GT(n_bonded_touching, 10u);     // bonded pairs were skipped
    EXPECT_GT(n_slip_scale, c.size() / 4); // and many histories were large
    EXPECT_GT(ref.slip_dissipation, 0.0);  // so that contacts slipped
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < dim; ++a)
        EXPECT_LT(off(force_sum[i][a], f_ref[i][a], f_scale), 1e-10) << "particle " << i;
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < n_rotations<dim>; ++a)
        EXPECT_LT(off(moment_sum[i][a], m_ref[i][a], f_scale * 1e-3), 1e-10) << "particle " << i;
    EXPECT_EQ(t.n_touching, ref.n_touching);
    EXPECT_NEAR(t.force_sum, ref.force_sum, 1e-12 * ref.force_sum);

    // With gravity the kernel adds each particle's weight after its last pair
    // term: the sums above plus m g, to the bit, and none on the pebbles (in
    // every block of the two phases).
    ASSERT_GE(c.n_blocks(), 3u);
    Vector<dim> g;
    for (int a = 0; a < dim; ++a)
      g[a] = -9.81 * (a + 1);
    ContactList<dim>           c_g = c_start;
    std::vector<Vector<dim>>   force_g(n, Vector<dim>::Constant(7.0));
    std::vector<Rotation<dim>> moment_g(n, Rotation<dim>::Constant(7.0));
    model->particle_contacts(p, c_g, dt, energies, force_g, moment_g, &g);
    std::size_t n_other = 0;
    for (std::size_t i = 0; i < n; ++i)
      {
        Vector<dim> expected = force_sum[i];
        if (!p.in_clump(i))
          for (int a = 0; a < dim; ++a)
            {
              volatile double weight = p.mass[i] * g[a]; // rounded on its own, as in the kernel
              expected[a] += weight;
            }
        n_other += force_g[i] != expected || moment_g[i] != moment_sum[i];
      }
    EXPECT_EQ(n_other, 0u) << "particles whose sum is not the pairs' sum plus their weight";
    EXPECT_EQ(c_g.shear_force, c.shear_force);
    if (energies)
      {
        EXPECT_NEAR(t.strain_energy, ref.strain_energy, 1e-12 * ref.strain_energy);
        EXPECT_NEAR(t.slip_dissipation, ref.slip_dissipation, 1e-12 * ref.slip_dissipation);
        EXPECT_NEAR(t.dashpot_dissipation, ref.dashpot_dissipation, 1e-12 * ref.dashpot_dissipation);
      }

    // The stiffness sums of the time-step estimate (add_contact_stiffness)
    // run block by block, in parallel, and give each particle its terms in
    // the order of the pair list: the same bits as the whole list in one
    // block, on 1, 2 and 3 threads.
    const std::vector<Wall<dim>> no_walls;
    ContactList<dim>             one_block = c;
    one_block.block_start                  = {0, static_cast<std::uint32_t>(n)};
    WallContactList<dim> wc_blocks, wc_one;
    wc_blocks.index_blocks(c.block_start);
    wc_one.index_blocks(one_block.block_start);
    std::vector<double> kt_ref(n, 0.0), kr_ref(n, 0.0);
    model->add_contact_stiffness(p, one_block, no_walls, wc_one, kt_ref, kr_ref);
    std::size_t n_stiff = 0;
    for (std::size_t i = 0; i < n; ++i)
      n_stiff += kt_ref[i] > 0 && kr_ref[i] > 0;
    EXPECT_GT(n_stiff, n / 2);
    const int threads_before = omp_get_max_threads();
    for (const int threads : {1, 2, 3})
      {
        omp_set_num_threads(threads);
        std::vector<double> kt(n, 0.0), kr(n, 0.0);
        model->add_contact_stiffness(p, c, no_walls, wc_blocks, kt, kr);
        EXPECT_EQ(kt, kt_ref) << threads << " threads";
        EXPECT_EQ(kr, kr_ref) << threads << " threads";
      }
    omp_set_num_threads(threads_before);
  }
} // namespace

TEST(PairKernel, LinearStiffnessMatchesTheLawContactByContact)
{
  for (const bool energies : {false, true})
    {
      check_kernel<2, Linear>(false, energies, 1);
      check_kernel<3, Linear>(false, energies, 2);
    }
}

TEST(PairKernel, LinearDeformabilityMatchesTheLawContactByContact)
{
  for (const bool energies : {false, true})
    {
      check_kernel<2, Linear>(true, energies, 3);
      check_kernel<3, Linear>(true, energies, 4);
    }
}

TEST(PairKernel, HertzMatchesTheLawContactByContact)
{
  for (const bool energies : {false, true})
    {
      check_kernel<2, Hertz>(false, energies, 5);
      check_kernel<3, Hertz>(false, energies, 6);
    }
}
