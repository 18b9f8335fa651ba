#include "sim/run/simulation_impl.h"

namespace sim {

void Simulation::Impl::handle_contacts(SimObserver* obs) {
  const VehicleState& v = vehicle.state();
  OrientedRect rect;
  rect.center_W = Vec2(v.x_m, v.y_m);
  rect.yaw_rad = v.yaw_rad;
  rect.length_m = sc.vehicle.robot.length_m;
  rect.width_m = sc.vehicle.robot.width_m;
  const Contact c = sc.obstacles->penetration(rect);
  if (c.colliding) {
    vehicle.resolve_contact(c.normal_W, c.depth_m);  // pushed out, the velocity into the obstacle removed
    if (!in_contact) {
      ++sum.collisions;
      if (obs) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "chassis hit obstacle %d at (%.2f, %.2f), depth %.3f m", c.obstacle_id,
                      c.point_W.x(), c.point_W.y(), c.depth_m);
        obs->on_event({v.time_s, "collision", buf});
      }
    }
  }
  // A contact episode ends only once the chassis is 1 cm clear, so resting against a wall (pushed
  // out to the surface every step) counts as one collision, not one per step.
  if (c.colliding) {
    in_contact = true;
  } else if (in_contact) {
    OrientedRect grown = rect;
    grown.length_m += 0.02;
    grown.width_m += 0.02;
    in_contact = sc.obstacles->penetration(grown).colliding;
  }
}

}  // namespace sim
