// The live view of `crater watch`: one line redrawn in place (progress bar, simulated time,
// speed, ETA and the projectile's depth, velocity and a_y/g), a new line for state changes.
// Speed and ETA appear only once the solver has measured them.
#pragma once

#include "crater/v1/events.pb.h"

namespace crater_cli {

class LiveView {
 public:
  LiveView(double projectile_radius, double gravity)
      : projectile_radius_(projectile_radius), gravity_(gravity) {}

  void show(const crater::v1::JobEvent& e);
  void end_line();

 private:
  void redraw();

  double projectile_radius_;
  double gravity_;  // numerics.gravity of the spec, for a_y/g
  crater::v1::Progress progress_;
  crater::v1::KinematicsBatch kinematics_;
  bool open_ = false;
};

}  // namespace crater_cli
