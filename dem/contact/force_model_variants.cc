// The contact-force kernels once per instruction set, in one translation unit
// compiled for the baseline x86-64 processor whatever DEMFEM_NATIVE says
// (dem/CMakeLists.txt): the headers below, and every out-of-line function they
// make, run on any x86-64 processor; only the kernels of each copy, and what is
// inlined into them, use the instructions of its `#pragma GCC target`
// (docs/adr/0012-kernel-dispatch.md). All copies round every operation alike
// (no -ffast-math, -ffp-contract=off): they give the same bits.
#include <dem/contact/contact_laws.h>
#include <dem/contact/force_model.h>
#include <dem/contact/force_model_variants.h>
#include <dem/core/deterministic_reduction.h>
#include <dem/core/thread_shares.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace dem
{
  namespace
  {
    namespace baseline
    {
#include <dem/contact/force_model_kernels.h>
    } // namespace baseline
  }   // namespace
} // namespace dem

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define DEMFEM_KERNEL_VARIANTS 1
// x86-64-v3 (without LZCNT, MOVBE and F16C, which these kernels do not use and
// __builtin_cpu_supports() cannot test).
#pragma GCC push_options
#pragma GCC target("avx2,fma,bmi,bmi2,popcnt")
namespace dem
{
  namespace
  {
    namespace avx2
    {
#include <dem/contact/force_model_kernels.h>
    } // namespace avx2
  }   // namespace
} // namespace dem
#pragma GCC pop_options

// x86-64-v4, 512-bit vectors preferred.
#pragma GCC push_options
#pragma GCC target(                                                                                          \
    "avx512f,avx512cd,avx512vl,avx512bw,avx512dq,avx2,fma,bmi,bmi2,popcnt,prefer-vector-width=512")
namespace dem
{
  namespace
  {
    namespace avx512
    {
#include <dem/contact/force_model_kernels.h>
    } // namespace avx512
  }   // namespace
} // namespace dem
#pragma GCC pop_options
#else
// Only the baseline copy (wide_copies_built() says so).
namespace dem
{
  namespace
  {
    namespace avx2   = baseline;
    namespace avx512 = baseline;
  } // namespace
} // namespace dem
#endif

namespace dem::kernel_variants
{
  bool wide_copies_built()
  {
#ifdef DEMFEM_KERNEL_VARIANTS
    return true;
#else
    return false;
#endif
  }

  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_baseline(const std::string           &law,
                                                 const std::vector<Material> &materials)
  {
    return baseline::make_model<dim>(law, materials);
  }

  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_avx2(const std::string &law, const std::vector<Material> &materials)
  {
    return avx2::make_model<dim>(law, materials);
  }

  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_avx512(const std::string &law, const std::vector<Material> &materials)
  {
    return avx512::make_model<dim>(law, materials);
  }

#define DEMFEM_INSTANTIATE(f)                                                                                \
  template std::unique_ptr<ForceModel<2>> f<2>(const std::string &, const std::vector<Material> &);          \
  template std::unique_ptr<ForceModel<3>> f<3>(const std::string &, const std::vector<Material> &);
  DEMFEM_INSTANTIATE(make_baseline)
  DEMFEM_INSTANTIATE(make_avx2)
  DEMFEM_INSTANTIATE(make_avx512)
#undef DEMFEM_INSTANTIATE
} // namespace dem::kernel_variants
