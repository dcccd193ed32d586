// The DSP of audio.direction, free of DDS so the unit tests drive it directly: a radix-2 FFT,
// the level of a window, SRP-PHAT direction of arrival for a microphone array, and a framer that
// cuts a stream of chunks into overlapping windows.
//
// Array frame as ROS REP 103: x ahead, y left. Azimuth in radians, 0 = straight ahead,
// positive = to the left (counter-clockwise). A source at azimuth θ in the far field reaches the
// microphone at r_i earlier by (r_i · u(θ)) / c, u(θ) = (cos θ, sin θ): its delay relative to
// the origin is t_i = -(x_i cos θ + y_i sin θ) / c.
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "beckon/geometry/angles.hpp"

namespace beckon::doa {

using Complex = std::complex<double>;

// A microphone position in the array frame, metres.
struct Point {
  double x = 0;
  double y = 0;
};

// The smallest power of two >= n (1 for n <= 1).
std::size_t next_power_of_two(std::size_t n);

// In-place iterative radix-2 FFT of one size. Tables are made once, so a transform allocates
// nothing.
class Fft {
 public:
  explicit Fft(std::size_t size);  // a power of two >= 2; std::invalid_argument otherwise
  std::size_t size() const { return n_; }
  // X[k] = sum_n x[n] e^{-2 pi i k n / N}
  void forward(std::span<Complex> data) const { transform(data, false); }
  // x[n] = 1/N sum_k X[k] e^{+2 pi i k n / N}, so inverse(forward(x)) == x
  void inverse(std::span<Complex> data) const;

 private:
  void transform(std::span<Complex> data, bool inverse) const;
  std::size_t n_;
  std::vector<std::size_t> bit_reversed_;
  std::vector<Complex> twiddle_;  // e^{-2 pi i k / N}, k < N/2
};

// Level of interleaved PCM16, dB re full scale: 20 log10(RMS / 32768) over every sample of every
// channel after removing each channel's mean (a DC offset is not sound). A full-scale square wave
// is 0 dB, a full-scale sine -3 dB. -infinity for silence or no samples.
double level_dbfs(std::span<const std::int16_t> interleaved, std::size_t channels);

struct Settings {
  std::vector<Point> mics;  // one per channel, in channel order
  std::uint32_t sample_rate = 16000;
  std::size_t window_frames = 1024;  // analysis window (zero-padded to a power of two)
  double speed_of_sound = 343.0;     // m/s
  double min_frequency = 300.0;      // Hz, PHAT band: bins outside it are ignored
  double max_frequency = 4000.0;     // Hz, clamped below the Nyquist frequency
  double resolution_deg = 1.0;       // spacing of the candidate azimuths before refinement
  double phat_beta = 0.7;            // whitening exponent: X / |X|^beta; 1 = pure PHAT
};

// One window's direction.
struct Estimate {
  double azimuth = 0;     // rad, in the array's coverage
  double confidence = 0;  // 0..1: sharpness x agreement (see Estimator)
  double response = 0;    // mean GCC-PHAT over the pairs at the azimuth, -1..1
  double sharpness = 0;   // 0..1
  double agreement = 0;   // 0..1
};

// SRP-PHAT. Per window: Hann window, FFT per channel, whitened cross-power spectrum per
// microphone pair, G_ij(k) = X_i X_j* / |X_i X_j|^beta (beta = 1: PHAT, the phase only; the
// default 0.7 leaves strong bins some more weight, which holds up better in noise), and for every
// candidate azimuth θ the generalised cross-correlation of each pair at the delay it implies,
//   R_ij(θ) = sum_{k in band} Re(G_ij(k) e^{i w_k tau_ij(θ)}) / sum_k |G_ij(k)|,  tau_ij = t_i -
//   t_j,
// evaluated in the frequency domain (exact for fractional delays, no upsampled IFFT), -1..1. The
// steered response P(θ) = mean over pairs of R_ij(θ); its best grid point is refined by a
// parabola through it and its neighbours.
//
// Confidence = sharpness x agreement, both 0..1:
//   sharpness = (P(θ*) - mean_θ P) / (1 - mean_θ P), clamped: how far the peak stands above the
//               average response (1 = every bin of every pair in phase at θ*, 0 = no peak);
//   agreement = mean over pairs of max(0, R_ij(θ*)) / max_θ R_ij(θ): 1 when every pair's own
//               correlation is at its best at θ*.
//
// Coverage: a linear (collinear) array cannot tell the two sides of its axis apart, so the
// azimuths scanned are the half plane of ±90° around the broadside normal that points most
// ahead (+x; for an array along x, the one to the left): for an array along y that is
// -90°..+90°. A planar array with mics off one line scans the full circle, -180°..+180°.
class Estimator {
 public:
  // std::invalid_argument naming the problem: fewer than 2 microphones, no two apart, a band
  // without an FFT bin at this rate, a non-positive window, speed or resolution.
  explicit Estimator(Settings settings);

  const Settings& settings() const { return settings_; }
  std::size_t channels() const { return settings_.mics.size(); }
  bool full_circle() const { return full_circle_; }
  double min_azimuth() const { return grid_.front(); }  // rad
  double max_azimuth() const { return full_circle_ ? grid_.front() + 2 * geometry::kPi : grid_.back(); }
  // The frequency band really used (the configured one cut to FFT bins below Nyquist), Hz.
  double band_low() const;
  double band_high() const;

  // window: exactly window_frames frames of interleaved PCM16, one channel per microphone;
  // std::invalid_argument otherwise.
  Estimate estimate(std::span<const std::int16_t> window);

  // Candidate azimuths (rad) and the steered response there, from the last estimate.
  const std::vector<double>& grid() const { return grid_; }
  const std::vector<double>& response() const { return response_; }


 private:
  struct Pair {
    std::size_t i;
    std::size_t j;
    double dx;  // r_i - r_j, m
    double dy;
  };

  double tau(const Pair& p, double azimuth) const;  // t_i - t_j, s
  Complex whiten(Complex x) const;
  // R_ij at delay tau over the band (pair's cross spectrum in cross_[p]).
  double correlation(std::size_t p, double tau_s) const;

  Settings settings_;
  std::size_t fft_size_ = 0;
  std::size_t bin_low_ = 0;   // first bin of the band
  std::size_t bin_high_ = 0;  // last bin of the band (inclusive)
  bool full_circle_ = false;
  double beta_ = 1.0;
  std::vector<Pair> pairs_;
  std::vector<double> grid_;  // rad
  // e^{i w tau} at the band's first bin and its rotation from bin to bin, [pair * angles + angle]
  std::vector<double> start_re_, start_im_, step_re_, step_im_;
  std::vector<double> hann_;  // window_frames
  Fft fft_;
  // Scratch, sized once (estimate allocates nothing).
  std::vector<Complex> buffer_;                    // fft_size
  std::vector<std::vector<Complex>> whitened_;     // per channel, band bins: X / |X|
  std::vector<std::vector<Complex>> cross_;        // per pair, band bins: G_ij
  std::vector<double> pair_norm_;                  // per pair: sum of |G_ij| over the band
  std::vector<double> pair_response_;              // [pair * angles + angle]
  std::vector<double> response_;                   // per angle
  std::vector<double> phase_re_, phase_im_, sum_;  // per angle, while scanning one pair
};

// Cuts a stream of interleaved frames into windows of window_frames, hop_frames apart. Windows
// never span a reset().
class Framer {
 public:
  Framer(std::size_t channels, std::size_t window_frames, std::size_t hop_frames);

  struct Window {
    std::uint64_t first_frame;  // index of its first frame since construction
    std::vector<std::int16_t> samples;
  };

  // Whole frames only (the caller checks); frames are numbered on across calls.
  void push(std::span<const std::int16_t> interleaved);
  // The next complete window, in order; nullopt until enough frames came.
  std::optional<Window> next();
  // Forget buffered frames (a new stream, a gap): the next window starts at the next frame.
  void reset();
  std::uint64_t frames_received() const { return received_; }

 private:
  std::size_t channels_;
  std::size_t window_;
  std::size_t hop_;
  std::vector<std::int16_t> buffer_;  // frames from buffer_first_ on
  std::uint64_t buffer_first_ = 0;
  std::uint64_t next_start_ = 0;  // first frame of the next window
  std::uint64_t received_ = 0;
};

}  // namespace beckon::doa
