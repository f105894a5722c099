// Processing of the sampled histories of a shaken model: accelerometers from
// velocities, a zero-phase low-pass filter, amplitude spectra and their ratio
// (the transfer function of a dam between base and crest).
#pragma once

#include <vector>

namespace studies::dam
{
  /// The derivative of samples taken every `dt`: central differences inside,
  /// one-sided at the two ends (an accelerometer from a velocity history).
  std::vector<double> differentiate(const std::vector<double> &v, double dt);

  /**
   * A second-order Butterworth low-pass filter of cut-off `cutoff` [Hz] (the
   * bilinear transform with the cut-off prewarped), run forward and then
   * backward over the samples: no phase shift, the gain squared, i.e.
   * 1 / (1 + (f / fc)^4), one half at the cut-off. Before the first sample
   * (and after the last, backward) the signal is taken as steady at that
   * sample. Throws std::invalid_argument for a cut-off not in (0, 1 / (2 dt)).
   */
  std::vector<double> low_pass(const std::vector<double> &x, double dt, double cutoff);

  /// |X(f)| of the samples at each frequency of `f` [Hz]: the discrete-time
  /// Fourier transform dt sum_k x_k exp(-2 pi i f k dt), exact for any f.
  std::vector<double> amplitude_spectrum(const std::vector<double> &x, double dt,
                                         const std::vector<double> &f);

  /**
   * Konno-Ohmachi smoothing of a spectrum y(f) (Konno and Ohmachi 1998, Bull.
   * Seism. Soc. Am. 88(1) 228-241), the usual smoothing of spectral ratios:
   * at each fc the mean of y weighted by [sin(b log10(f / fc)) / (b log10(f / fc))]^4,
   * a window of constant width on a logarithmic axis (b = 20: about +-10 % of fc).
   * The frequencies must be above 0.
   */
  std::vector<double> konno_ohmachi(const std::vector<double> &f, const std::vector<double> &y,
                                    double b = 20);

  /// The largest |x| of the samples.
  double peak(const std::vector<double> &x);

  /// The transfer function of a response over an input sampled together:
  /// frequencies, the ratio of their smoothed amplitude spectra, the
  /// frequency of its highest peak and its fundamental (fundamental_frequency()).
  struct SpectralRatio
  {
    std::vector<double> frequency, ratio;
    double              peak_frequency = 0, peak_ratio = 0;
    double              fundamental = 0;
  };

  /// The first resonance of a transfer function: the lowest frequency at
  /// which `ratio` has a local maximum of at least `share` of its largest
  /// value (a higher mode may peak a little higher than the first where the
  /// two are of nearly the same height). 0 where the ratio is nowhere above 0.
  double fundamental_frequency(const std::vector<double> &frequency, const std::vector<double> &ratio,
                               double share = 0.9);

  /**
   * |R(f)| / |I(f)| on `n` frequencies from `f0` to `f1` [Hz], each spectrum
   * smoothed first (konno_ohmachi() with `b`); where the input's smoothed
   * spectrum is below `floor` times its largest value the ratio is not
   * trusted and set to 0 (a sweep puts no energy outside its band).
   */
  SpectralRatio spectral_ratio(const std::vector<double> &response, const std::vector<double> &input,
                               double dt, double f0, double f1, int n = 400, double b = 20,
                               double floor = 0.05);
} // namespace studies::dam
