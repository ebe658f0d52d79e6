#include "mbot_core/sim/battery.h"

#include <algorithm>
#include <cmath>

#include "mbot_core/common/random.h"

namespace mbot::sim {
namespace {

bool nonNegativeFinite(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

std::string BatteryParams::validate(const std::string& p) const {
  if (!(std::isfinite(full_voltage_v) && full_voltage_v > 0.0)) {
    return p + "full_voltage_v must be finite and > 0";
  }
  if (!(std::isfinite(empty_voltage_v) && empty_voltage_v >= 0.0 &&
        empty_voltage_v <= full_voltage_v)) {
    return p + "empty_voltage_v must be finite, >= 0 and <= full_voltage_v";
  }
  if (!nonNegativeFinite(drain_v_per_hour_idle)) {
    return p + "drain_v_per_hour_idle must be finite and >= 0";
  }
  if (!(nonNegativeFinite(drain_v_per_hour_full_load) &&
        drain_v_per_hour_full_load >= drain_v_per_hour_idle)) {
    return p + "drain_v_per_hour_full_load must be finite and >= drain_v_per_hour_idle";
  }
  if (!nonNegativeFinite(sag_v_full_load)) return p + "sag_v_full_load must be finite and >= 0";
  if (!nonNegativeFinite(noise_stddev_v)) return p + "noise_stddev_v must be finite and >= 0";
  return "";
}

Battery::Battery(const BatteryParams& params)
    : params_(params), open_circuit_v_(params.full_voltage_v), volts_(params.full_voltage_v) {}

void Battery::step(double dt_s, double load, std::mt19937_64& rng) {
  if (!(dt_s > 0.0)) return;
  const double l = std::isfinite(load) ? std::clamp(load, 0.0, 1.0) : 0.0;
  const double drain_v_per_s =
      (params_.drain_v_per_hour_idle +
       (params_.drain_v_per_hour_full_load - params_.drain_v_per_hour_idle) * l) /
      3600.0;
  open_circuit_v_ = std::max(params_.empty_voltage_v, open_circuit_v_ - drain_v_per_s * dt_s);
  double v = open_circuit_v_ - params_.sag_v_full_load * l;
  if (params_.noise_stddev_v > 0.0) v += params_.noise_stddev_v * common::gaussian(rng);
  volts_ = v;
}

}  // namespace mbot::sim
