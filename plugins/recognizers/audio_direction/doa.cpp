#include "doa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace beckon::doa {
namespace {

using geometry::kPi;

std::string number(double v) {
  std::string s = std::to_string(v);
  // std::to_string gives six decimals; trailing zeros say nothing.
  if (s.find('.') != std::string::npos) {
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
  }
  return s;
}


// Complex products written out: std::complex's operator* calls __muldc3 for the NaN/Inf rules of
// C99 Annex G, several times slower in the inner loops, and no value here is ever infinite.
inline Complex mul(Complex a, Complex b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}
inline Complex mul_conj(Complex a, Complex b) {  // a * conj(b)
  return {a.real() * b.real() + a.imag() * b.imag(), a.imag() * b.real() - a.real() * b.imag()};
}

}  // namespace

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// --- FFT -----------------------------------------------------------------------------------

Fft::Fft(std::size_t size) : n_(size) {
  if (size < 2 || (size & (size - 1)) != 0)
    throw std::invalid_argument("FFT size " + std::to_string(size) + " is not a power of two >= 2");
  std::size_t bits = 0;
  while ((std::size_t{1} << bits) < n_) ++bits;
  bit_reversed_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    std::size_t r = 0;
    for (std::size_t b = 0; b < bits; ++b)
      if (i & (std::size_t{1} << b)) r |= std::size_t{1} << (bits - 1 - b);
    bit_reversed_[i] = r;
  }
  twiddle_.resize(n_ / 2);
  // Each twiddle from its own angle, not by repeated multiplication, so errors do not add up.
  for (std::size_t k = 0; k < n_ / 2; ++k)
    twiddle_[k] = std::polar(1.0, -2 * kPi * static_cast<double>(k) / static_cast<double>(n_));
}

void Fft::inverse(std::span<Complex> data) const {
  transform(data, true);
  const double scale = 1.0 / static_cast<double>(n_);
  for (Complex& x : data) x *= scale;
}

void Fft::transform(std::span<Complex> data, bool inverse) const {
  if (data.size() != n_)
    throw std::invalid_argument("FFT of " + std::to_string(data.size()) + " points with a " +
                                std::to_string(n_) + "-point plan");
  for (std::size_t i = 0; i < n_; ++i)
    if (i < bit_reversed_[i]) std::swap(data[i], data[bit_reversed_[i]]);
  for (std::size_t len = 2; len <= n_; len <<= 1) {
    const std::size_t half = len / 2;
    const std::size_t stride = n_ / len;
    for (std::size_t start = 0; start < n_; start += len)
      for (std::size_t k = 0; k < half; ++k) {
        Complex w = twiddle_[k * stride];
        if (inverse) w = std::conj(w);
        const Complex odd = mul(data[start + k + half], w);
        data[start + k + half] = data[start + k] - odd;
        data[start + k] += odd;
      }
  }
}

// --- level ---------------------------------------------------------------------------------

double level_dbfs(std::span<const std::int16_t> interleaved, std::size_t channels) {
  if (channels == 0 || interleaved.size() < channels)
    return -std::numeric_limits<double>::infinity();
  const std::size_t frames = interleaved.size() / channels;
  double sum_squares = 0;
  for (std::size_t c = 0; c < channels; ++c) {
    double sum = 0;
    double squares = 0;
    for (std::size_t f = 0; f < frames; ++f) {
      const double x = interleaved[f * channels + c];
      sum += x;
      squares += x * x;
    }
    const double mean = sum / static_cast<double>(frames);
    sum_squares += std::max(0.0, squares - static_cast<double>(frames) * mean * mean);
  }
  const double rms = std::sqrt(sum_squares / static_cast<double>(frames * channels));
  if (rms <= 0) return -std::numeric_limits<double>::infinity();
  return 20 * std::log10(rms / 32768.0);
}

// --- SRP-PHAT ------------------------------------------------------------------------------

namespace {

// Checked before any member that depends on them is built.
Settings checked(Settings s) {
  if (s.mics.size() < 2)
    throw std::invalid_argument("need at least 2 microphones, got " +
                                std::to_string(s.mics.size()));
  for (const Point& p : s.mics)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw std::invalid_argument("microphone position is not a finite number");
  if (s.sample_rate == 0) throw std::invalid_argument("sample rate is 0");
  if (s.window_frames < 4)
    throw std::invalid_argument("window of " + std::to_string(s.window_frames) +
                                " frames is too short (at least 4)");
  if (!(s.speed_of_sound > 0)) throw std::invalid_argument("speed of sound must be positive");
  if (!(s.resolution_deg > 0) || s.resolution_deg > 90)
    throw std::invalid_argument("angle resolution must be in (0, 90] degrees");
  if (!(s.phat_beta >= 0 && s.phat_beta <= 1))
    throw std::invalid_argument("PHAT exponent must be in 0..1");
  if (!(s.min_frequency >= 0) || !(s.max_frequency > s.min_frequency))
    throw std::invalid_argument("frequency band " + number(s.min_frequency) + ".." +
                                number(s.max_frequency) + " Hz is empty");
  return s;
}

}  // namespace

Estimator::Estimator(Settings settings)
    : settings_(checked(std::move(settings))),
      fft_size_(next_power_of_two(settings_.window_frames)),
      fft_(fft_size_) {
  beta_ = settings_.phat_beta;
  const double fs = settings_.sample_rate;
  const auto n = static_cast<double>(fft_size_);
  bin_low_ = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(settings_.min_frequency * n / fs)));
  // Nyquist bin excluded: it has no phase.
  bin_high_ = std::min(fft_size_ / 2 - 1,
                       static_cast<std::size_t>(std::floor(settings_.max_frequency * n / fs)));
  if (bin_low_ > bin_high_)
    throw std::invalid_argument("frequency band " + number(settings_.min_frequency) + ".." +
                                number(settings_.max_frequency) +
                                " Hz holds no FFT bin below the Nyquist frequency at " +
                                std::to_string(settings_.sample_rate) + " Hz");

  const std::vector<Point>& mics = settings_.mics;
  for (std::size_t i = 0; i < mics.size(); ++i)
    for (std::size_t j = i + 1; j < mics.size(); ++j) {
      const double dx = mics[i].x - mics[j].x;
      const double dy = mics[i].y - mics[j].y;
      // Coincident microphones hear the same: no information.
      if (std::hypot(dx, dy) > 1e-4) pairs_.push_back({i, j, dx, dy});
    }
  if (pairs_.empty()) throw std::invalid_argument("all microphones are at the same position");

  // Collinear (within 1 mm of the principal axis) arrays are ambiguous across their axis.
  double cx = 0, cy = 0;
  for (const Point& p : mics) {
    cx += p.x;
    cy += p.y;
  }
  cx /= static_cast<double>(mics.size());
  cy /= static_cast<double>(mics.size());
  double sxx = 0, syy = 0, sxy = 0;
  for (const Point& p : mics) {
    sxx += (p.x - cx) * (p.x - cx);
    syy += (p.y - cy) * (p.y - cy);
    sxy += (p.x - cx) * (p.y - cy);
  }
  const double axis = 0.5 * std::atan2(2 * sxy, sxx - syy);
  double nx = -std::sin(axis), ny = std::cos(axis);  // normal of the axis
  double off_axis = 0;
  for (const Point& p : mics)
    off_axis = std::max(off_axis, std::fabs((p.x - cx) * nx + (p.y - cy) * ny));
  full_circle_ = off_axis > 1e-3;
  const double step_rad = settings_.resolution_deg * kPi / 180;
  if (full_circle_) {
    const auto count =
        std::max<std::size_t>(8, static_cast<std::size_t>(std::lround(2 * kPi / step_rad)));
    for (std::size_t a = 0; a < count; ++a)
      grid_.push_back(-kPi + 2 * kPi * static_cast<double>(a) / static_cast<double>(count));
  } else {
    // The broadside half plane that looks most ahead; for an array along x, the left one.
    if (std::fabs(nx) < 1e-9 ? ny < 0 : nx < 0) {
      nx = -nx;
      ny = -ny;
    }
    const double centre = std::atan2(ny, nx);
    const auto count =
        std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(kPi / step_rad)) + 1);
    for (std::size_t a = 0; a < count; ++a)
      grid_.push_back(centre - kPi / 2 +
                      kPi * static_cast<double>(a) / static_cast<double>(count - 1));
  }
  // e^{i w_k tau} of every pair and azimuth at the band's first bin, and its rotation per bin.
  const double dw = 2 * kPi * fs / n;
  for (const Pair& p : pairs_)
    for (const double az : grid_) {
      const double t = tau(p, az);
      start_re_.push_back(std::cos(dw * static_cast<double>(bin_low_) * t));
      start_im_.push_back(std::sin(dw * static_cast<double>(bin_low_) * t));
      step_re_.push_back(std::cos(dw * t));
      step_im_.push_back(std::sin(dw * t));
    }

  hann_.resize(settings_.window_frames);
  // Periodic Hann: overlapped at half a window it sums flat, so no part of the sound is lost.
  for (std::size_t i = 0; i < hann_.size(); ++i)
    hann_[i] =
        0.5 - 0.5 * std::cos(2 * kPi * static_cast<double>(i) / static_cast<double>(hann_.size()));
  const std::size_t bins = bin_high_ - bin_low_ + 1;
  buffer_.resize(fft_size_);
  whitened_.assign(mics.size(), std::vector<Complex>(bins));
  cross_.assign(pairs_.size(), std::vector<Complex>(bins));
  pair_norm_.resize(pairs_.size());
  pair_response_.resize(grid_.size() * pairs_.size());
  response_.resize(grid_.size());
  phase_re_.resize(grid_.size());
  phase_im_.resize(grid_.size());
  sum_.resize(grid_.size());
}

double Estimator::band_low() const {
  return static_cast<double>(bin_low_) * settings_.sample_rate / static_cast<double>(fft_size_);
}
double Estimator::band_high() const {
  return static_cast<double>(bin_high_) * settings_.sample_rate / static_cast<double>(fft_size_);
}

Complex Estimator::whiten(Complex x) const {
  // |X|^-beta: beta 1 keeps the phase only (PHAT); below 1 strong bins keep some weight. A bin
  // without energy (digital silence) says nothing: 0.
  const double m = std::abs(x);
  if (!(m > 1e-9)) return {};
  return x / (beta_ == 1.0 ? m : std::pow(m, beta_));
}

double Estimator::tau(const Pair& p, double azimuth) const {
  // t_i - t_j with t = -(r . u) / c
  return -(p.dx * std::cos(azimuth) + p.dy * std::sin(azimuth)) / settings_.speed_of_sound;
}

double Estimator::correlation(std::size_t p, double tau_s) const {
  // e^{i w_k tau} for consecutive bins by one rotation per bin: two sincos per call instead of
  // one per bin; over a few hundred bins the rounding stays near 1e-14.
  const double dw = 2 * kPi * settings_.sample_rate / static_cast<double>(fft_size_);
  Complex phasor = std::polar(1.0, dw * static_cast<double>(bin_low_) * tau_s);
  const Complex step = std::polar(1.0, dw * tau_s);
  double sum = 0;
  for (const Complex& g : cross_[p]) {
    sum += g.real() * phasor.real() - g.imag() * phasor.imag();
    phasor = mul(phasor, step);
  }
  return pair_norm_[p] > 0 ? sum / pair_norm_[p] : 0.0;
}

Estimate Estimator::estimate(std::span<const std::int16_t> window) {
  const std::size_t channels = settings_.mics.size();
  const std::size_t frames = settings_.window_frames;
  if (window.size() != frames * channels)
    throw std::invalid_argument("window holds " + std::to_string(window.size()) +
                                " samples, expected " + std::to_string(frames) + " frames x " +
                                std::to_string(channels) + " channels");

  // Two real channels per complex FFT (one as the real part, one as the imaginary part), then
  // split by the conjugate symmetry of real signals' spectra.
  const std::size_t n = fft_size_;
  for (std::size_t c = 0; c < channels; c += 2) {
    const bool two = c + 1 < channels;
    for (std::size_t f = 0; f < frames; ++f)
      buffer_[f] = {hann_[f] * window[f * channels + c],
                    two ? hann_[f] * window[f * channels + c + 1] : 0.0};
    std::fill(buffer_.begin() + static_cast<std::ptrdiff_t>(frames), buffer_.end(), Complex{});
    fft_.forward(buffer_);
    for (std::size_t k = bin_low_; k <= bin_high_; ++k) {
      const Complex z = buffer_[k];
      const Complex zc = std::conj(buffer_[n - k]);
      const Complex a = 0.5 * (z + zc);
      const Complex b = Complex(0, -0.5) * (z - zc);
      whitened_[c][k - bin_low_] = whiten(a);
      if (two) whitened_[c + 1][k - bin_low_] = whiten(b);
    }
  }
  for (std::size_t p = 0; p < pairs_.size(); ++p) {
    const auto& xi = whitened_[pairs_[p].i];
    const auto& xj = whitened_[pairs_[p].j];
    double norm = 0;
    for (std::size_t k = 0; k < xi.size(); ++k) {
      cross_[p][k] = mul_conj(xi[k], xj[k]);
      norm += std::abs(cross_[p][k]);
    }
    pair_norm_[p] = norm;
  }

  // Every pair's correlation at every candidate azimuth. Bins outer, azimuths inner: the
  // azimuths' phasors advance independently, so the inner loop pipelines (and vectorises),
  // where one phasor chain per azimuth would wait on each multiplication.
  const std::size_t np = pairs_.size();
  const std::size_t count = grid_.size();
  for (std::size_t p = 0; p < np; ++p) {
    const std::size_t base = p * count;
    std::copy_n(start_re_.begin() + static_cast<std::ptrdiff_t>(base), count, phase_re_.begin());
    std::copy_n(start_im_.begin() + static_cast<std::ptrdiff_t>(base), count, phase_im_.begin());
    std::fill(sum_.begin(), sum_.end(), 0.0);
    const double* step_re = step_re_.data() + base;
    const double* step_im = step_im_.data() + base;
    double* re = phase_re_.data();
    double* im = phase_im_.data();
    double* sum = sum_.data();
    for (const Complex& g : cross_[p]) {
      const double gr = g.real(), gi = g.imag();
      for (std::size_t a = 0; a < count; ++a) {
        sum[a] += gr * re[a] - gi * im[a];
        const double r = re[a] * step_re[a] - im[a] * step_im[a];
        im[a] = re[a] * step_im[a] + im[a] * step_re[a];
        re[a] = r;
      }
    }
    const double norm = pair_norm_[p];
    for (std::size_t a = 0; a < count; ++a)
      pair_response_[base + a] = norm > 0 ? sum[a] / norm : 0.0;
  }
  std::size_t best = 0;
  for (std::size_t a = 0; a < count; ++a) {
    double total = 0;
    for (std::size_t p = 0; p < np; ++p) total += pair_response_[p * count + a];
    response_[a] = total / static_cast<double>(np);
    if (response_[a] > response_[best]) best = a;
  }

  // Parabola through the peak and its neighbours (the grid wraps on a full circle; at the edge
  // of a half plane there is nothing beyond, so the edge stays).
  const double step = full_circle_ ? 2 * kPi / static_cast<double>(count) : grid_[1] - grid_[0];
  double azimuth = grid_[best];
  const bool inner = full_circle_ || (best > 0 && best + 1 < count);
  if (inner) {
    const double left = response_[(best + count - 1) % count];
    const double centre = response_[best];
    const double right = response_[(best + 1) % count];
    const double curvature = left - 2 * centre + right;
    if (curvature < 0) azimuth += step * std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5);
  }

  Estimate e;
  double peak = 0;
  double agreement = 0;
  for (std::size_t p = 0; p < np; ++p) {
    const double r = correlation(p, tau(pairs_[p], azimuth));
    peak += r;
    double own_best = -1;
    for (std::size_t a = 0; a < count; ++a)
      own_best = std::max(own_best, pair_response_[p * count + a]);
    if (own_best > 0) agreement += std::clamp(r / own_best, 0.0, 1.0);
  }
  peak /= static_cast<double>(np);
  double mean = 0;
  for (const double r : response_) mean += r;
  mean /= static_cast<double>(count);
  e.azimuth = geometry::wrap_radians(azimuth);
  e.response = peak;
  e.sharpness = 1 - mean > 1e-12 ? std::clamp((peak - mean) / (1 - mean), 0.0, 1.0) : 0.0;
  e.agreement = agreement / static_cast<double>(np);
  e.confidence = e.sharpness * e.agreement;
  return e;
}

// --- framing -------------------------------------------------------------------------------

Framer::Framer(std::size_t channels, std::size_t window_frames, std::size_t hop_frames)
    : channels_(std::max<std::size_t>(1, channels)),
      window_(std::max<std::size_t>(1, window_frames)),
      hop_(std::max<std::size_t>(1, hop_frames)) {}

void Framer::push(std::span<const std::int16_t> interleaved) {
  buffer_.insert(buffer_.end(), interleaved.begin(), interleaved.end());
  received_ += interleaved.size() / channels_;
}

std::optional<Framer::Window> Framer::next() {
  const std::uint64_t end = buffer_first_ + buffer_.size() / channels_;
  std::optional<Window> out;
  if (next_start_ + window_ <= end) {
    const auto from = static_cast<std::ptrdiff_t>((next_start_ - buffer_first_) * channels_);
    const auto* first = buffer_.data() + from;
    out = Window{next_start_, std::vector<std::int16_t>(first, first + window_ * channels_)};
    next_start_ += hop_;
  }
  // Frames before the next window are not needed again (with hop > window, some never were).
  const std::uint64_t keep_from = std::min(next_start_, end);
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(
                                                       (keep_from - buffer_first_) * channels_));
  buffer_first_ = keep_from;
  return out;
}

void Framer::reset() {
  buffer_.clear();
  buffer_first_ = received_;
  next_start_ = received_;
}

}  // namespace beckon::doa
