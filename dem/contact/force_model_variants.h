// The contact-force kernels compiled for each instruction set (force_model_variants.cc);
// make_force_model() chooses among them (dem/contact/force_model.cc).
#pragma once

#include <dem/contact/force_model.h>

#include <memory>
#include <string>
#include <vector>

namespace dem::kernel_variants
{
  /// Whether the AVX2 and AVX-512 copies were compiled as such (GCC on
  /// x86-64); otherwise make_avx2() and make_avx512() give the baseline kernels.
  bool wide_copies_built();

  /// The force model of contact law `law` with the kernels of one instruction
  /// set: the x86-64 baseline (SSE2), x86-64-v3 (AVX2, FMA, BMI2) or
  /// x86-64-v4 (AVX-512 F, CD, VL, BW, DQ); null for an unknown law. Call the
  /// last two only where the processor has the instructions.
  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_baseline(const std::string           &law,
                                                 const std::vector<Material> &materials);
  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_avx2(const std::string &law, const std::vector<Material> &materials);
  template <int dim>
  std::unique_ptr<ForceModel<dim>> make_avx512(const std::string           &law,
                                               const std::vector<Material> &materials);
} // namespace dem::kernel_variants
