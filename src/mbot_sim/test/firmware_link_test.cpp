// The simulated Pico's host link: the firmware core behind the pty stops the motors in the
// control step after the last process holding the pty's slave goes (closed or killed with
// SIGKILL), stays stopped until a new host opens the port and sends a TIMESYNC, and the pty
// keeps working for that new host. Also the USB cable (unplug / plug).
#include "mbot_sim/firmware_link.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mbot/protocol.h"
#include "mbot_core/common/occupancy_map.h"

namespace {

using mbot_sim::FirmwareLink;

// A 4 x 4 m empty room, the robot in its middle.
std::unique_ptr<mbot::sim::Simulator> makeSim() {
  mbot::common::OccupancyMap m;
  const int n = 82;
  m.width = m.height = n;
  m.resolution_m = 0.05;
  m.cells.assign(static_cast<std::size_t>(n) * n, mbot::common::kFreeCell);
  for (int i = 0; i < n; ++i) {
    m.cells[i] = m.cells[static_cast<std::size_t>(n - 1) * n + i] = mbot::common::kOccupiedCell;
    m.cells[static_cast<std::size_t>(i) * n] = m.cells[static_cast<std::size_t>(i) * n + n - 1] =
        mbot::common::kOccupiedCell;
  }
  mbot::sim::SimulatorOptions o;
  o.initial_pose = {1.0, 2.05, 0.0};
  std::string error;
  auto sim = mbot::sim::Simulator::create(o, mbot::sim::World(m), &error);
  EXPECT_TRUE(sim) << error;
  return sim;
}

template <typename T>
std::vector<uint8_t> frame(uint16_t topic, const T& payload) {
  std::vector<uint8_t> out(MBOT_MAX_FRAME);
  const int n = mbot_encode_frame(topic, &payload, sizeof(T), out.data(), out.size());
  out.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return out;
}

// TIMESYNC then VEL_CMD, in one write as mbot_driver sends them.
std::vector<uint8_t> syncAndDrive(float vx, double sim_time_s) {
  std::vector<uint8_t> b =
      frame(MBOT_TOPIC_TIMESYNC, mbot_timestamp_t{static_cast<int64_t>(1.7e15 + sim_time_s * 1e6)});
  const auto cmd = frame(MBOT_TOPIC_VEL_CMD, mbot_twist2d_t{0, vx, 0.0f, 0.0f});
  b.insert(b.end(), cmd.begin(), cmd.end());
  return b;
}

// The driver's end of the port: opens the link path like /dev/mbot_lcm.
class Host {
 public:
  explicit Host(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ >= 0) {
      termios tio{};
      tcgetattr(fd_, &tio);
      cfmakeraw(&tio);
      tcsetattr(fd_, TCSANOW, &tio);
    }
    mbot_decoder_init(&dec_);
  }
  ~Host() { close(); }
  bool ok() const { return fd_ >= 0; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void send(const std::vector<uint8_t>& b) {
    ASSERT_EQ(::write(fd_, b.data(), b.size()), static_cast<ssize_t>(b.size()));
  }
  // Frames received since the last call (decoded; counts per topic in encoders).
  int drainFrames() {
    uint8_t buf[4096];
    int frames = 0;
    for (ssize_t n; (n = ::read(fd_, buf, sizeof(buf))) > 0;) {
      frames += mbot_decoder_feed(&dec_, buf, static_cast<std::size_t>(n), nullptr, nullptr);
    }
    return frames;
  }
  const mbot_decoder_t& decoder() const { return dec_; }

 private:
  int fd_ = -1;
  mbot_decoder_t dec_;
};

class FirmwareLinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir[] = "/tmp/mbot_sim_link_test_XXXXXX";
    ASSERT_NE(mkdtemp(dir), nullptr);
    dir_ = dir;
    port_ = dir_ + "/lcm";
    sim_ = makeSim();
    ASSERT_TRUE(sim_);
    mbot_params_t params;
    mbot_params_default(&params);  // the simulator's true motors are near the default line
    std::string error;
    ASSERT_TRUE(link_.open(port_, params, &error)) << error;
    period_steps_ = static_cast<uint64_t>(
        std::llround(link_.controlPeriodS() * sim_->options().physics_rate_hz));
  }
  void TearDown() override {
    link_.unplug();
    ::rmdir(dir_.c_str());
  }
  // Physics up to the next firmware step, then that step.
  void controlStep() {
    for (uint64_t i = 0; i < period_steps_; ++i) sim_->step();
    link_.step(sim_.get());
  }
  // Drives for `seconds` of sim time, the host re-sending TIMESYNC + VEL_CMD every 0.1 s.
  void drive(Host* host, float vx, double seconds) {
    const int steps = static_cast<int>(std::lround(seconds / link_.controlPeriodS()));
    for (int i = 0; i < steps; ++i) {
      if (i % 10 == 0) host->send(syncAndDrive(vx, sim_->time()));
      controlStep();
      host->drainFrames();
    }
  }
  // Control steps until ground-truth |vx| < 0.01 m/s; the sim time it took (inf: not in 2 s).
  double timeToStop() {
    const double t0 = sim_->time();
    while (sim_->time() - t0 < 2.0) {
      if (std::fabs(sim_->trueTwist().vx_mps) < 0.01) return sim_->time() - t0;
      controlStep();
    }
    return INFINITY;
  }
  bool motorsOff() const { return sim_->duty()[0] == 0.0f && sim_->duty()[1] == 0.0f; }

  std::string dir_, port_;
  std::unique_ptr<mbot::sim::Simulator> sim_;
  FirmwareLink link_;
  uint64_t period_steps_ = 10;
};

TEST_F(FirmwareLinkTest, NoHostYetMeansNoOutputAndIdleMotors) {
  for (int i = 0; i < 20; ++i) controlStep();
  EXPECT_FALSE(link_.hostConnected());
  EXPECT_TRUE(motorsOff());
  Host host(port_);
  ASSERT_TRUE(host.ok());
  controlStep();
  EXPECT_TRUE(link_.hostConnected());
  EXPECT_EQ(host.drainFrames(), 0);  // quiet until a TIMESYNC; nothing stale in the pty
}

TEST_F(FirmwareLinkTest, ClosingTheSlaveStopsTheMotorsInTheNextControlStep) {
  Host host(port_);
  ASSERT_TRUE(host.ok());
  drive(&host, 0.25f, 1.5);
  ASSERT_TRUE(link_.hostConnected());
  ASSERT_GT(sim_->trueTwist().vx_mps, 0.2);
  ASSERT_FALSE(motorsOff());
  EXPECT_GT(host.decoder().stats.frames_ok, 100u);
  host.send(syncAndDrive(0.25f, sim_->time()));  // a fresh TIMESYNC: the timeout is 1 s away
  host.close();
  controlStep();
  EXPECT_FALSE(link_.hostConnected());
  EXPECT_TRUE(motorsOff()) << sim_->duty()[0] << " " << sim_->duty()[1];
  EXPECT_EQ(link_.app().synced, 0);
  EXPECT_EQ(link_.app().host_disconnects, 1u);
  // Coasts to a stop on the motors' lag alone, well inside the 1 s TIMESYNC timeout.
  const double stop_s = timeToStop();
  EXPECT_LT(stop_s, 0.5);
  for (int i = 0; i < 50; ++i) {
    controlStep();
    EXPECT_TRUE(motorsOff()) << i;
  }
}

TEST_F(FirmwareLinkTest, KillMinus9OfTheHostStopsTheMotorsInTheNextControlStep) {
  const std::vector<uint8_t> go = syncAndDrive(0.25f, sim_->time());
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the "driver": opens the port, sends one command, then hangs
    const int fd = ::open(port_.c_str(), O_RDWR | O_NOCTTY);
    if (fd < 0 || ::write(fd, go.data(), go.size()) != static_cast<ssize_t>(go.size())) _exit(1);
    const char c = 1;
    if (::write(ready[1], &c, 1) != 1) _exit(1);
    for (;;) pause();
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  for (int i = 0; i < 30; ++i) controlStep();  // 0.3 s: inside the 0.5 s command timeout
  EXPECT_TRUE(link_.hostConnected());
  EXPECT_FALSE(motorsOff());
  EXPECT_GT(sim_->trueTwist().vx_mps, 0.05);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  controlStep();
  EXPECT_FALSE(link_.hostConnected());
  EXPECT_TRUE(motorsOff());
}

TEST_F(FirmwareLinkTest, ANewHostAfterAHangUpNeedsATimesyncAndThenDrives) {
  {
    Host first(port_);
    ASSERT_TRUE(first.ok());
    drive(&first, 0.25f, 1.0);
    ASSERT_GT(sim_->trueTwist().vx_mps, 0.2);
  }  // closed
  controlStep();
  ASSERT_TRUE(motorsOff());
  for (int i = 0; i < 100; ++i) controlStep();  // 1 s without a host: the robot at rest
  Host second(port_);
  ASSERT_TRUE(second.ok());
  // Commands without a TIMESYNC are not obeyed and nothing is published.
  for (int i = 0; i < 30; ++i) {
    second.send(frame(MBOT_TOPIC_VEL_CMD, mbot_twist2d_t{0, 0.25f, 0.0f, 0.0f}));
    controlStep();
    EXPECT_TRUE(link_.hostConnected());
    EXPECT_TRUE(motorsOff()) << i;
  }
  EXPECT_EQ(second.drainFrames(), 0);
  // TIMESYNC + command: the link works for the new host, cleanly from its first byte.
  drive(&second, 0.25f, 1.5);
  EXPECT_GT(sim_->trueTwist().vx_mps, 0.2);
  EXPECT_GT(second.decoder().stats.frames_ok, 500u);
  EXPECT_EQ(second.decoder().stats.resync_bytes, 0u);
  EXPECT_EQ(second.decoder().stats.checksum_errors, 0u);
  EXPECT_EQ(link_.app().host_disconnects, 1u);
}

TEST_F(FirmwareLinkTest, UnplugStopsAndPlugGivesAWorkingPortAtTheSamePath) {
  Host host(port_);
  ASSERT_TRUE(host.ok());
  drive(&host, 0.25f, 1.0);
  ASSERT_FALSE(motorsOff());
  link_.unplug();
  EXPECT_FALSE(link_.plugged());
  EXPECT_NE(::access(port_.c_str(), F_OK), 0);  // the link is gone, as /dev/mbot_lcm would be
  controlStep();
  EXPECT_TRUE(motorsOff());
  EXPECT_FALSE(link_.hostConnected());
  host.close();
  std::string error;
  ASSERT_TRUE(link_.plug(&error)) << error;
  EXPECT_TRUE(link_.plugged());
  for (int i = 0; i < 50; ++i) controlStep();
  Host again(port_);
  ASSERT_TRUE(again.ok());
  drive(&again, 0.25f, 1.5);
  EXPECT_GT(sim_->trueTwist().vx_mps, 0.2);
  EXPECT_GT(again.decoder().stats.frames_ok, 500u);
}

}  // namespace
