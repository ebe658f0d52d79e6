#include "mbot_core/sim/imu.h"

#include <cmath>

#include "mbot_core/common/random.h"

namespace mbot::sim {
namespace {

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
bool nonNegativeFinite(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

std::string ImuParams::validate(const std::string& p) const {
  if (!finite3(gyro_bias_radps)) return p + "gyro_bias_radps must be finite";
  if (!nonNegativeFinite(gyro_noise_stddev_radps)) {
    return p + "gyro_noise_stddev_radps must be finite and >= 0";
  }
  if (!nonNegativeFinite(gyro_bias_walk_radps_per_sqrt_s)) {
    return p + "gyro_bias_walk_radps_per_sqrt_s must be finite and >= 0";
  }
  if (!finite3(accel_bias_mps2)) return p + "accel_bias_mps2 must be finite";
  if (!nonNegativeFinite(accel_noise_stddev_mps2)) {
    return p + "accel_noise_stddev_mps2 must be finite and >= 0";
  }
  if (!(std::isfinite(accel_bandwidth_hz) && accel_bandwidth_hz > 0.0)) {
    return p + "accel_bandwidth_hz must be finite and > 0";
  }
  if (!std::isfinite(gravity_mps2)) return p + "gravity_mps2 must be finite";
  if (!std::isfinite(temperature_start_c)) return p + "temperature_start_c must be finite";
  if (!std::isfinite(temperature_final_c)) return p + "temperature_final_c must be finite";
  if (!(std::isfinite(temperature_time_constant_s) && temperature_time_constant_s > 0.0)) {
    return p + "temperature_time_constant_s must be finite and > 0";
  }
  if (!nonNegativeFinite(temperature_noise_stddev_c)) {
    return p + "temperature_noise_stddev_c must be finite and >= 0";
  }
  return "";
}

Imu::Imu(const ImuParams& params) : params_(params), gyro_bias_(params.gyro_bias_radps) {
  for (int i = 0; i < 3; ++i) {
    sample_.gyro_radps[i] = gyro_bias_[i];
    sample_.accel_mps2[i] = params_.accel_bias_mps2[i];
  }
  sample_.accel_mps2[2] += params_.gravity_mps2;
  sample_.temperature_c = params_.temperature_start_c;
}

void Imu::update(double dt_s, const std::array<double, 3>& true_rate_radps,
                 const std::array<double, 3>& true_accel_mps2, std::mt19937_64& rng) {
  if (!(dt_s > 0.0)) return;
  elapsed_s_ += dt_s;
  const double walk = params_.gyro_bias_walk_radps_per_sqrt_s * std::sqrt(dt_s);
  const double alpha = -std::expm1(-2.0 * M_PI * params_.accel_bandwidth_hz * dt_s);
  for (int i = 0; i < 3; ++i) {
    if (walk > 0.0) gyro_bias_[i] += walk * common::gaussian(rng);
    double g = true_rate_radps[i] + gyro_bias_[i];
    if (params_.gyro_noise_stddev_radps > 0.0)
      g += params_.gyro_noise_stddev_radps * common::gaussian(rng);
    sample_.gyro_radps[i] = g;

    accel_filtered_[i] += alpha * (true_accel_mps2[i] - accel_filtered_[i]);
    double a = accel_filtered_[i] + params_.accel_bias_mps2[i];
    if (i == 2) a += params_.gravity_mps2;
    if (params_.accel_noise_stddev_mps2 > 0.0)
      a += params_.accel_noise_stddev_mps2 * common::gaussian(rng);
    sample_.accel_mps2[i] = a;
  }
  double t =
      params_.temperature_final_c + (params_.temperature_start_c - params_.temperature_final_c) *
                                        std::exp(-elapsed_s_ / params_.temperature_time_constant_s);
  if (params_.temperature_noise_stddev_c > 0.0) {
    t += params_.temperature_noise_stddev_c * common::gaussian(rng);
  }
  sample_.temperature_c = t;
}

}  // namespace mbot::sim
