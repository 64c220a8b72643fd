// The onInit skeleton every nodelet of the package shares (docs/CONTRACTS.md 8.6, as pcl_ros's
// PCLNodelet): load the parameters strictly (params.h: every key required, an unknown key or a
// failed check refuses to start, naming it), then advertise the diagnostics and start the stage.
// A stage implements loadParameters (get + check, nothing else) and start (advertise, subscribe,
// timers); it never reads a parameter elsewhere.
#pragma once

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>

#include <sstream>
#include <string>

#include "params.h"

namespace turbine_matching {

inline diagnostic_msgs::KeyValue kv(const std::string& k, const std::string& v) {
  diagnostic_msgs::KeyValue out;
  out.key = k;
  out.value = v;
  return out;
}
template <typename T>
diagnostic_msgs::KeyValue kv(const std::string& k, T v) {
  std::ostringstream s;
  s << v;
  return kv(k, s.str());
}

class StageNodelet : public nodelet::Nodelet {
 protected:
  /// Reads every parameter of the stage from `p` and checks it (p.check). No side effects.
  virtual void loadParameters(ParamLoader& p) = 0;
  /// Called once the parameters are valid: advertise, subscribe, start timers.
  virtual void start() = 0;
  /// Whether the stage reports on /diagnostics (the publisher is advertised before start()).
  virtual bool hasDiagnostics() const { return false; }

  /// Publishes one status on /diagnostics, named "<nodelet name>: <what>".
  void publishStatus(diagnostic_msgs::DiagnosticStatus s, const std::string& what,
                     const ros::Time& stamp) {
    s.name = getName() + ": " + what;
    s.hardware_id = "turbine_matching";
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = stamp;
    arr.status.push_back(std::move(s));
    diag_pub_.publish(arr);
  }

 private:
  void onInit() final {
    ParamLoader p(getPrivateNodeHandle(), getName());
    loadParameters(p);
    if (!p.finish()) return;  // refuse to start (logged by the loader); the manager keeps running
    if (hasDiagnostics())
      diag_pub_ = getNodeHandle().advertise<diagnostic_msgs::DiagnosticArray>("diagnostics", 1);
    start();
  }

  ros::Publisher diag_pub_;
};

}  // namespace turbine_matching
