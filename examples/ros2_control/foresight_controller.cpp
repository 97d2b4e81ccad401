// A ros2_control controller that streams Foresight's learned feed-forward commands.
//
// DOCUMENTATION ONLY: this file is not compiled or tested in this repository (there is no ROS
// install here). It shows how the C ABI (include/foresight.h, library libforesight_c) fits a
// controller_interface::ControllerInterface on ROS 2 Humble or newer; adapt names and error
// handling to your stack. Build libforesight_c with `cargo build --release -p foresight-c`.
//
// What it does: it takes a trajectory_msgs/JointTrajectory on ~/joint_trajectory, samples it
// at the model's dt (0.05 s for the paper's models), tells the stepper where it ends
// (fs_stepper_set_end: its length and final deceleration, so the commands blend onto the goal)
// and, once per dt, hands the desired points t ... t + fs_stepper_points - 1 to
// fs_stepper_step, which returns the command for t + dt: feed-forward's without its smoothing
// filter (the correction led by the model's lead, the acceleration matched, the goal blend),
// already clamped into the joint limits of the model file. Between two model ticks the command
// is interpolated linearly. fs_stepper_step does not allocate, lock or throw, so it is safe in
// update(); everything that allocates (loading, fs_stepper_new) happens in on_configure /
// on_activate. (A controller that gets whole trajectories could as well call fs_feedforward
// once per message, outside the real-time loop, and play its commands back.)

#include <foresight.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "controller_interface/controller_interface.hpp"
#include "pluginlib/class_list_macros.hpp"
#include "rclcpp/rclcpp.hpp"
#include "realtime_tools/realtime_buffer.h"
#include "trajectory_msgs/msg/joint_trajectory.hpp"

namespace foresight_control {

using controller_interface::CallbackReturn;
using controller_interface::InterfaceConfiguration;
using controller_interface::interface_configuration_type;
using trajectory_msgs::msg::JointTrajectory;

class ForesightController : public controller_interface::ControllerInterface {
public:
  CallbackReturn on_init() override {
    auto_declare<std::string>("model", "");
    return CallbackReturn::SUCCESS;
  }

  CallbackReturn on_configure(const rclcpp_lifecycle::State &) override {
    const std::string path = get_node()->get_parameter("model").as_string();
    FsModel *model = nullptr;
    if (fs_model_load(path.c_str(), &model) != FS_OK) {
      RCLCPP_ERROR(get_node()->get_logger(), "foresight: %s", fs_last_error());
      return CallbackReturn::ERROR;
    }
    model_.reset(model);
    n_ = fs_model_joint_count(model);
    dt_ = fs_model_dt(model);
    joints_.clear();
    for (size_t j = 0; j < n_; ++j) joints_.emplace_back(fs_model_joint_name(model, j));
    cmd_.assign(3 * n_, 0.0);  // positions, velocities, accelerations (the last unused here)
    prev_.assign(3 * n_, 0.0);
    next_.assign(3 * n_, 0.0);
    sub_ = get_node()->create_subscription<JointTrajectory>(
        "~/joint_trajectory", rclcpp::SystemDefaultsQoS(),
        [this](const JointTrajectory::SharedPtr msg) { pending_.writeFromNonRT(msg); });
    return CallbackReturn::SUCCESS;
  }

  InterfaceConfiguration command_interface_configuration() const override {
    InterfaceConfiguration c{interface_configuration_type::INDIVIDUAL, {}};
    for (const auto &j : joints_) {
      c.names.push_back(j + "/position");
      c.names.push_back(j + "/velocity");
    }
    return c;
  }

  InterfaceConfiguration state_interface_configuration() const override {
    return {interface_configuration_type::NONE, {}};
  }

  CallbackReturn on_activate(const rclcpp_lifecycle::State &) override {
    FsStepper *stepper = nullptr;
    if (fs_stepper_new(model_.get(), &stepper) != FS_OK) {  // refuses a forward (FIN) model
      RCLCPP_ERROR(get_node()->get_logger(), "foresight: %s", fs_last_error());
      return CallbackReturn::ERROR;
    }
    stepper_.reset(stepper);
    points_ = fs_stepper_points(stepper);  // k + D + 1: the lookahead and the stream's delay
    window_.assign(3 * n_ * points_, 0.0);
    return CallbackReturn::SUCCESS;
  }

  CallbackReturn on_deactivate(const rclcpp_lifecycle::State &) override {
    stepper_.reset();
    return CallbackReturn::SUCCESS;
  }

  controller_interface::return_type update(const rclcpp::Time &, const rclcpp::Duration &period) override {
    auto msg = *pending_.readFromRT();
    if (msg && msg != traj_) {  // a new trajectory: start from rest at its first point
      traj_ = msg;
      elapsed_ = 0.0;
      tick_ = -1;
      fs_stepper_reset(stepper_.get());
      if (!traj_->points.empty()) {
        t_len_ = static_cast<size_t>(std::floor(seconds(traj_->points.back().time_from_start) / dt_)) + 1;
        // Refused only for a one-point trajectory: the stream then holds it without a blend.
        fs_stepper_set_end(stepper_.get(), t_len_, final_deceleration());
      }
    }
    if (!traj_ || traj_->points.empty()) return controller_interface::return_type::OK;
    elapsed_ += period.seconds();
    const long tick = static_cast<long>(std::floor(elapsed_ / dt_));
    while (tick_ < tick) {  // one model step per dt, possibly several after a late cycle
      ++tick_;
      prev_ = cmd_;
      // The desired points tick_ ... tick_ + points_ - 1, the final point repeated past the end;
      // past the end the stepper sends the goal itself.
      for (size_t p = 0; p < points_; ++p) {
        const size_t k = std::min(static_cast<size_t>(tick_) + p, t_len_ - 1);
        sample(static_cast<double>(k) * dt_, &window_[3 * n_ * p]);
      }
      size_t clamped = 0;
      const int rc = fs_stepper_step(stepper_.get(), window_.data(), window_.size(), cmd_.data(),
                                     cmd_.size(), &clamped);
      if (rc != FS_OK) {  // a NaN in the plan: send the plan itself for this tick
        std::copy(window_.begin() + 3 * n_, window_.begin() + 6 * n_, cmd_.begin());
      }
    }
    const double s = std::clamp(elapsed_ / dt_ - tick, 0.0, 1.0);
    for (size_t j = 0; j < n_; ++j) {
      command_interfaces_[2 * j].set_value(prev_[j] + s * (cmd_[j] - prev_[j]));
      command_interfaces_[2 * j + 1].set_value(prev_[n_ + j] + s * (cmd_[n_ + j] - prev_[n_ + j]));
    }
    return controller_interface::return_type::OK;
  }

private:
  static double seconds(const builtin_interfaces::msg::Duration &d) { return d.sec + 1e-9 * d.nanosec; }

  // Seconds from the last sample where the desired joint speed stops falling towards the end,
  // to the end (the final deceleration fs_stepper_set_end asks for).
  double final_deceleration() {
    auto speed = [this](size_t k) {
      sample(static_cast<double>(k) * dt_, next_.data());
      double s2 = 0.0;
      for (size_t j = 0; j < n_; ++j) s2 += next_[n_ + j] * next_[n_ + j];
      return std::sqrt(s2);
    };
    size_t peak = t_len_ - 1;
    while (peak > 0 && speed(peak - 1) >= speed(peak)) --peak;
    return static_cast<double>(t_len_ - 1 - peak) * dt_;
  }

  // Desired position, velocity, acceleration of every model joint at time t (s), linearly
  // interpolated between the message's points (assumes the message lists the model's joints in
  // the model's order; map them by name in a real controller).
  void sample(double t, double *out) const {
    const auto &pts = traj_->points;
    size_t k = 0;
    while (k + 2 < pts.size() && seconds(pts[k + 1].time_from_start) <= t) ++k;
    const auto &a = pts[k], &b = pts[std::min(k + 1, pts.size() - 1)];
    const double ta = seconds(a.time_from_start), tb = seconds(b.time_from_start);
    const double s = tb > ta ? std::clamp((t - ta) / (tb - ta), 0.0, 1.0) : 0.0;
    auto lerp = [s](const std::vector<double> &x, const std::vector<double> &y, size_t j) {
      return x.empty() ? 0.0 : x[j] + s * (y[j] - x[j]);
    };
    for (size_t j = 0; j < n_; ++j) {
      out[j] = lerp(a.positions, b.positions, j);
      out[n_ + j] = lerp(a.velocities, b.velocities, j);
      out[2 * n_ + j] = lerp(a.accelerations, b.accelerations, j);
    }
  }

  struct ModelFree { void operator()(FsModel *m) const { fs_model_free(m); } };
  struct StepperFree { void operator()(FsStepper *s) const { fs_stepper_free(s); } };
  std::unique_ptr<FsModel, ModelFree> model_;
  std::unique_ptr<FsStepper, StepperFree> stepper_;
  size_t n_ = 0;
  double dt_ = 0.05, elapsed_ = 0.0;
  long tick_ = -1;
  size_t t_len_ = 1, points_ = 0;
  std::vector<std::string> joints_;
  std::vector<double> cmd_, prev_, next_, window_;
  realtime_tools::RealtimeBuffer<std::shared_ptr<JointTrajectory>> pending_;
  std::shared_ptr<JointTrajectory> traj_;
  rclcpp::Subscription<JointTrajectory>::SharedPtr sub_;
};

}  // namespace foresight_control

PLUGINLIB_EXPORT_CLASS(foresight_control::ForesightController, controller_interface::ControllerInterface)
