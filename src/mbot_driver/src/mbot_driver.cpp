#include "mbot_driver/mbot_driver.h"

#include <mbot_msgs/MotorPwm.h>
#include <mbot_msgs/WheelEncoders.h>
#include <sensor_msgs/BatteryState.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>

#include <cstring>

#include "mbot_core/driver/stamp.h"
#include "mbot_driver/msg_conversion.h"

namespace mbot_driver {

MbotDriver::MbotDriver(ros::NodeHandle nh, ros::NodeHandle pnh, const DriverOptions& options)
    : options_(options),
      nh_(nh),
      pnh_(pnh),
      watchdog_(options.cmd_timeout_s),
      stampers_{mbot::driver::PicoStamper(options.max_stamp_skew_s),
                mbot::driver::PicoStamper(options.max_stamp_skew_s),
                mbot::driver::PicoStamper(options.max_stamp_skew_s),
                mbot::driver::PicoStamper(options.max_stamp_skew_s),
                mbot::driver::PicoStamper(options.max_stamp_skew_s)},
      imu_health_(options.imu_health) {
  mbot_decoder_init(&decoder_);
  encoders_pub_ = nh_.advertise<mbot_msgs::WheelEncoders>("mbot/encoders", 50);
  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu", 50);
  wheel_velocity_pub_ = nh_.advertise<sensor_msgs::JointState>("mbot/wheel_velocity", 50);
  motor_pwm_pub_ = nh_.advertise<mbot_msgs::MotorPwm>("mbot/motor_pwm", 50);
  battery_pub_ = nh_.advertise<sensor_msgs::BatteryState>("mbot/battery", 5);
  diagnostics_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("diagnostics", 5);
  cmd_vel_sub_ = nh_.subscribe("cmd_vel", 10, &MbotDriver::onCmdVel, this);
  motor_pwm_cmd_sub_ = nh_.subscribe("mbot/motor_pwm_cmd", 10, &MbotDriver::onMotorPwmCmd, this);
  reset_odometry_srv_ = pnh_.advertiseService("reset_odometry", &MbotDriver::onResetOdometry, this);
  reset_encoders_srv_ = pnh_.advertiseService("reset_encoders", &MbotDriver::onResetEncoders, this);
  heartbeat_timer_ = nh_.createTimer(ros::Duration(1.0 / options_.timesync_rate_hz),
                                     &MbotDriver::onHeartbeat, this);
  diagnostics_timer_ = nh_.createTimer(ros::Duration(1.0 / options_.diagnostics_rate_hz),
                                       &MbotDriver::onDiagnostics, this);
  reader_ = std::thread(&MbotDriver::readerLoop, this);
}

MbotDriver::~MbotDriver() {
  stop_ = true;
  if (reader_.joinable()) reader_.join();
}

void MbotDriver::readerLoop() {
  uint8_t buf[1024];
  bool reported_missing = false;
  while (!stop_ && ros::ok()) {
    if (!connected_) {
      std::string error;
      bool opened;
      {
        std::lock_guard<std::mutex> lock(port_mutex_);
        opened = port_.open(options_.port, &error);
      }
      if (!opened) {
        if (!reported_missing) {
          ROS_ERROR("mbot_driver: cannot open Pico port %s: %s; retrying every %.1f s",
                    options_.port.c_str(), error.c_str(), options_.reconnect_period_s);
          reported_missing = true;
        }
        {
          std::lock_guard<std::mutex> lock(state_mutex_);
          last_error_ = "cannot open " + options_.port + ": " + error;
        }
        // Sleep in short slices so shutdown stays prompt.
        const ros::WallTime until =
            ros::WallTime::now() + ros::WallDuration(options_.reconnect_period_s);
        while (!stop_ && ros::ok() && ros::WallTime::now() < until) ros::WallDuration(0.05).sleep();
        continue;
      }
      ROS_INFO("mbot_driver: connected to Pico port %s", options_.port.c_str());
      reported_missing = false;
      {
        std::lock_guard<std::mutex> lock(state_mutex_);
        mbot_decoder_init(&decoder_);
        watchdog_.reset();  // a (re)connected Pico starts with its motors stopped
        for (mbot::driver::PicoStamper& s : stampers_) s.reset();  // and with a new clock
        last_error_.clear();
        ++reconnects_;
      }
      connected_ = true;
      // Start the heartbeat at once instead of waiting for the next timer tick (not before the
      // node has a clock: see onFrame).
      const ros::Time now = ros::Time::now();
      if (!now.isZero()) {
        const mbot_timestamp_t sync{toUtime(now)};
        send(MBOT_TOPIC_TIMESYNC, &sync, sizeof(sync));
      }
    }
    // Only this thread opens and closes the port, so it may wait in poll() without the lock;
    // writers take the lock so a write never races a close.
    std::string error;
    const long n = port_.readSome(buf, sizeof(buf), 50, &error);
    if (n < 0) {
      ROS_ERROR("mbot_driver: lost Pico port %s: %s; reconnecting", options_.port.c_str(),
                error.c_str());
      connected_ = false;
      {
        std::lock_guard<std::mutex> lock(port_mutex_);
        port_.close();
      }
      std::lock_guard<std::mutex> lock(state_mutex_);
      last_error_ = "lost " + options_.port + ": " + error;
      continue;
    }
    if (n > 0) {
      std::lock_guard<std::mutex> lock(state_mutex_);
      mbot_decoder_feed(&decoder_, buf, static_cast<size_t>(n), &MbotDriver::onFrameThunk, this);
    }
  }
  std::lock_guard<std::mutex> lock(port_mutex_);
  port_.close();
}

void MbotDriver::onFrameThunk(const mbot_frame_t* frame, void* self) {
  static_cast<MbotDriver*>(self)->onFrame(*frame);
}

ros::Time MbotDriver::stampFor(Stream stream, int64_t pico_utime) {
  const ros::Time now = ros::Time::now();
  const double s = stampers_[stream].stamp(pico_utime * 1e-6, now.toSec());
  return ros::Time(s);
}

// Called by the decoder with state_mutex_ held; the frame length was checked against its topic.
void MbotDriver::onFrame(const mbot_frame_t& frame) {
  last_frame_wall_ = ros::WallTime::now();
  have_frame_ = true;
  // With use_sim_time, ROS time is 0 until the node's first /clock message (a respawned driver:
  // a few hundred ms). A frame stamped then would carry the Pico's unsynchronised clock, seconds
  // or minutes before the rest of the robot's data (the odometry restarted its integrators and
  // mbot_slam saw its odometry jump back), so it is dropped: the encoder counts are cumulative,
  // the next frame carries the motion.
  if (ros::Time::now().isZero()) {
    ROS_WARN_ONCE(
        "mbot_driver: no ROS clock yet (use_sim_time, no /clock received): Pico frames "
        "are dropped until there is one");
    return;
  }
  switch (frame.topic) {
    case MBOT_TOPIC_ENCODERS: {
      mbot_encoders_t m;
      std::memcpy(&m, frame.payload, sizeof(m));
      encoders_pub_.publish(toWheelEncoders(m, stampFor(kEncodersStream, m.utime)));
      break;
    }
    case MBOT_TOPIC_IMU: {
      mbot_imu_t m;
      std::memcpy(&m, frame.payload, sizeof(m));
      const sensor_msgs::Imu imu =
          toImu(m, stampFor(kImuStream, m.utime), options_.imu_frame_id, options_.imu_covariance);
      mbot::odometry::ImuSample sample;
      sample.time_s = imu.header.stamp.toSec();
      sample.gyro_radps = {imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z};
      sample.accel_mps2 = {imu.linear_acceleration.x, imu.linear_acceleration.y,
                           imu.linear_acceleration.z};
      imu_health_.addSample(sample);
      imu_pub_.publish(imu);
      break;
    }
    case MBOT_TOPIC_MOTOR_VEL: {
      mbot_motor_vel_t m;
      std::memcpy(&m, frame.payload, sizeof(m));
      wheel_velocity_pub_.publish(toWheelVelocity(m, stampFor(kMotorVelStream, m.utime),
                                                  options_.left_wheel_joint,
                                                  options_.right_wheel_joint));
      break;
    }
    case MBOT_TOPIC_MOTOR_PWM: {
      mbot_motor_pwm_t m;
      std::memcpy(&m, frame.payload, sizeof(m));
      motor_pwm_pub_.publish(toMotorPwm(m, stampFor(kMotorPwmStream, m.utime)));
      break;
    }
    case MBOT_TOPIC_ANALOG_IN: {
      mbot_analog_t m;
      std::memcpy(&m, frame.payload, sizeof(m));
      battery_v_ = m.volts[3];
      battery_pub_.publish(toBattery(m, stampFor(kBatteryStream, m.utime)));
      break;
    }
    default:
      // ODOMETRY and VEL (the Pico's own encoder-only estimate) are superseded by the odometry
      // node; host-to-Pico topics echoed back are ignored.
      break;
  }
}

bool MbotDriver::send(uint16_t topic, const void* payload, uint16_t len) {
  uint8_t frame[MBOT_MAX_FRAME];
  const int n = mbot_encode_frame(topic, payload, len, frame, sizeof(frame));
  if (n < 0) return false;  // programming error: our own structs always fit
  std::string error;
  bool ok;
  {
    std::lock_guard<std::mutex> lock(port_mutex_);
    ok = connected_ && port_.writeAll(frame, static_cast<size_t>(n), &error);
  }
  if (!ok && connected_) {
    std::lock_guard<std::mutex> lock(state_mutex_);
    ++write_errors_;
    ROS_WARN_THROTTLE(5.0, "mbot_driver: writing %s failed: %s", mbot_topic_name(topic),
                      error.c_str());
  }
  return ok;
}

void MbotDriver::logLimited(LimitedField field, const char* topic, const char* name,
                            const mbot::driver::LimitedValue& v, const char* limit_name,
                            double limit) {
  // Throttled per field and kind (a ROS_WARN_THROTTLE here would be one throttle for all).
  const bool beyond_float = v.status == mbot::driver::LimitStatus::kBeyondFloatRange;
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    const ros::WallTime now = ros::WallTime::now();
    ros::WallTime& last = last_limit_log_[2 * field + (beyond_float ? 1 : 0)];
    if (!last.isZero() && (now - last).toSec() < kLimitLogPeriodS) return;
    last = now;
  }
  if (beyond_float) {
    ROS_WARN(
        "mbot_driver: %s %s = %g is beyond float range (the Pico would get inf and drop it): "
        "clamped to %g (%s)",
        topic, name, v.input, v.value, limit_name);
  } else {
    ROS_WARN("mbot_driver: %s %s = %g is beyond %s = %g: clamped to %g", topic, name, v.input,
             limit_name, limit, v.value);
  }
}

void MbotDriver::onCmdVel(const geometry_msgs::Twist& msg) {
  const ros::Time now = ros::Time::now();
  mbot_twist2d_t cmd;
  mbot::driver::LimitedTwist limited;
  if (!toTwist2D(msg, toUtime(now), options_.velocity_limits, &cmd, &limited)) {
    std::lock_guard<std::mutex> lock(state_mutex_);
    ++rejected_commands_;
    ROS_WARN_THROTTLE(2.0, "mbot_driver: ignoring /cmd_vel with non-finite values (%f, %f)",
                      msg.linear.x, msg.angular.z);
    return;
  }
  if (limited.changed()) {
    if (limited.linear.changed()) {
      logLimited(kLinearField, "/cmd_vel", "linear.x", limited.linear, "max_linear_speed_m_s",
                 options_.velocity_limits.max_linear_speed_m_s);
    }
    if (limited.angular.changed()) {
      logLimited(kAngularField, "/cmd_vel", "angular.z", limited.angular, "max_angular_speed_rad_s",
                 options_.velocity_limits.max_angular_speed_rad_s);
    }
  }
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (limited.changed()) ++clamped_commands_;
    watchdog_.onCommand(now.toSec(), cmd.vx != 0.0f || cmd.wz != 0.0f);
  }
  send(MBOT_TOPIC_VEL_CMD, &cmd, sizeof(cmd));
}

void MbotDriver::onMotorPwmCmd(const mbot_msgs::MotorPwm& msg) {
  const ros::Time now = ros::Time::now();
  mbot_motor_pwm_t cmd;
  mbot::driver::LimitedDuty limited;
  if (!toMotorPwmCmd(msg, toUtime(now), &cmd, &limited)) {
    std::lock_guard<std::mutex> lock(state_mutex_);
    ++rejected_commands_;
    ROS_WARN_THROTTLE(2.0,
                      "mbot_driver: ignoring /mbot/motor_pwm_cmd with non-finite duty (%f, %f)",
                      msg.left, msg.right);
    return;
  }
  if (limited.left.changed()) {
    logLimited(kLeftDutyField, "/mbot/motor_pwm_cmd", "left", limited.left, "the duty limit",
               mbot::driver::kMaxDuty);
  }
  if (limited.right.changed()) {
    logLimited(kRightDutyField, "/mbot/motor_pwm_cmd", "right", limited.right, "the duty limit",
               mbot::driver::kMaxDuty);
  }
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (limited.changed()) ++clamped_commands_;
    watchdog_.onCommand(now.toSec(), cmd.pwm[0] != 0.0f || cmd.pwm[1] != 0.0f);
  }
  send(MBOT_TOPIC_MOTOR_PWM_CMD, &cmd, sizeof(cmd));
}

void MbotDriver::onHeartbeat(const ros::TimerEvent&) {
  if (!connected_) return;
  const ros::Time now = ros::Time::now();
  if (now.isZero()) return;  // no clock yet (see onFrame)
  const mbot_timestamp_t sync{toUtime(now)};
  send(MBOT_TOPIC_TIMESYNC, &sync, sizeof(sync));
  bool stop;
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    stop = watchdog_.shouldStop(now.toSec());
  }
  if (stop) {
    ROS_WARN("mbot_driver: /cmd_vel silent for %.2f s: stopping the robot", options_.cmd_timeout_s);
    const mbot_twist2d_t zero{toUtime(now), 0.0f, 0.0f, 0.0f};
    send(MBOT_TOPIC_VEL_CMD, &zero, sizeof(zero));
  }
}

void MbotDriver::onDiagnostics(const ros::TimerEvent&) {
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus status;
  status.name = "mbot_driver: Pico link";
  status.hardware_id = options_.port;
  auto add = [&status](const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    status.values.push_back(kv);
  };
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    const double age = have_frame_ ? (ros::WallTime::now() - last_frame_wall_).toSec() : -1.0;
    if (!connected_) {
      status.level = diagnostic_msgs::DiagnosticStatus::ERROR;
      status.message = last_error_.empty() ? "port not open" : last_error_;
    } else if (!have_frame_ || age > options_.stale_after_s) {
      status.level = diagnostic_msgs::DiagnosticStatus::WARN;
      status.message = "connected, no frames from the Pico";
    } else {
      status.level = diagnostic_msgs::DiagnosticStatus::OK;
      status.message = "receiving";
    }
    const mbot_decoder_stats_t& s = decoder_.stats;
    add("port", options_.port);
    add("connected", connected_ ? "true" : "false");
    add("frames_ok", std::to_string(s.frames_ok));
    add("checksum_errors", std::to_string(s.checksum_errors));
    add("resync_bytes", std::to_string(s.resync_bytes));
    add("unknown_topics", std::to_string(s.unknown_topics));
    add("length_errors", std::to_string(s.length_errors));
    add("last_frame_age_s", have_frame_ ? std::to_string(age) : "never");
    add("connections", std::to_string(reconnects_));
    add("write_errors", std::to_string(write_errors_));
    add("rejected_commands", std::to_string(rejected_commands_));
    add("clamped_commands", std::to_string(clamped_commands_));
    // How often a TIMESYNC stepped the Pico's clock back and the stamps were kept increasing.
    add("pico_clock_steps_absorbed", std::to_string(stampers_[kEncodersStream].absorbedSteps()));
    add("battery_v", std::to_string(battery_v_));
  }
  array.status.push_back(status);

  // IMU health: ERROR with the reason while the IMU frames are missing, all zero or frozen.
  diagnostic_msgs::DiagnosticStatus imu;
  imu.name = "mbot_driver: IMU";
  imu.hardware_id = options_.imu_frame_id;  // the link status has the port
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    const mbot::odometry::ImuHealthState state = imu_health_.check(ros::Time::now().toSec());
    const bool ok = state == mbot::odometry::ImuHealthState::kHealthy;
    imu.level =
        ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR;
    imu.message = ok ? "healthy" : imu_health_.reason();
    auto add_imu = [&imu](const std::string& key, const std::string& value) {
      diagnostic_msgs::KeyValue kv;
      kv.key = key;
      kv.value = value;
      imu.values.push_back(kv);
    };
    add_imu("state", mbot::odometry::imuHealthStateName(state));
    add_imu("reason", imu_health_.reason());
    add_imu("samples", std::to_string(imu_health_.samples()));
  }
  array.status.push_back(imu);
  diagnostics_pub_.publish(array);
}

bool MbotDriver::onResetOdometry(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  const mbot_pose2d_t pose{toUtime(ros::Time::now()), 0.0f, 0.0f, 0.0f};
  res.success = send(MBOT_TOPIC_ODOMETRY_RESET, &pose, sizeof(pose));
  res.message = res.success ? "Pico odometry reset to (0, 0, 0)" : "Pico port not connected";
  return true;
}

bool MbotDriver::onResetEncoders(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  mbot_encoders_t enc;
  std::memset(&enc, 0, sizeof(enc));
  enc.utime = toUtime(ros::Time::now());
  res.success = send(MBOT_TOPIC_ENCODERS_RESET, &enc, sizeof(enc));
  res.message = res.success ? "Pico encoder counters reset to 0" : "Pico port not connected";
  return true;
}

}  // namespace mbot_driver
