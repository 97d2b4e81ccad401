// A ros2_control controller that streams Foresight's learned feed-forward commands.
//
// DOCUMENTATION ONLY: this file is not compiled or tested in this repository (there is no ROS
// install here). It shows how the C ABI (include/foresight.h, library libforesight_c) fits a
// controller_interface::ControllerInterface on ROS 2 Humble or newer; adapt names and error
// handling to your stack. Build libforesight_c with `cargo build --release -p foresight-c`.
//
// What it does: it takes a trajectory_msgs/JointTrajectory on ~/joint_trajectory, samples it
// at the model's dt (0.05 s for the paper's models) and, once per dt, hands the desired
// samples at t and t + dt to fs_stepper_step_samples, which returns the command for t + dt,
// already clamped into the joint limits of the model file. Between two model ticks the command
// is interpolated linearly. fs_stepper_step_samples does not allocate, lock or throw, so it is
// safe in update(); everything that allocates (loading, fs_stepper_new) happens in
// on_configure / on_activate.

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
    cmd_.assign(2 * n_, 0.0);
    prev_.assign(2 * n_, 0.0);
    now_.assign(3 * n_, 0.0);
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
    }
    if (!traj_ || traj_->points.empty()) return controller_interface::return_type::OK;
    elapsed_ += period.seconds();
    const long tick = static_cast<long>(std::floor(elapsed_ / dt_));
    const double end = seconds(traj_->points.back().time_from_start);
    while (tick_ < tick) {  // one model step per dt, possibly several after a late cycle
      ++tick_;
      prev_ = cmd_;
      if ((tick_ + 1) * dt_ > end) {  // past the end: hold the desired goal (module docs)
        sample(end, next_.data());
        std::copy(next_.begin(), next_.begin() + 2 * n_, cmd_.begin());
        continue;
      }
      sample(tick_ * dt_, now_.data());
      sample((tick_ + 1) * dt_, next_.data());
      size_t clamped = 0;
      const int rc = fs_stepper_step_samples(stepper_.get(), n_, &now_[0], &now_[n_], &now_[2 * n_],
                                             &next_[0], &next_[n_], &next_[2 * n_], cmd_.data(),
                                             cmd_.size(), &clamped);
      if (rc != FS_OK) {  // a NaN in the plan: send the plan itself for this tick
        std::copy(next_.begin(), next_.begin() + 2 * n_, cmd_.begin());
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
  std::vector<std::string> joints_;
  std::vector<double> cmd_, prev_, now_, next_;
  realtime_tools::RealtimeBuffer<std::shared_ptr<JointTrajectory>> pending_;
  std::shared_ptr<JointTrajectory> traj_;
  rclcpp::Subscription<JointTrajectory>::SharedPtr sub_;
};

}  // namespace foresight_control

PLUGINLIB_EXPORT_CLASS(foresight_control::ForesightController, controller_interface::ControllerInterface)
