#pragma once
// Eq. (9), as seed-notes.md reads it: on an arc traversed at constant speed v every joint's
// acceleration is qdd_j = v^2 phi_j(s) with phi = q'' (kinematics.hpp), so the largest speed
// that keeps every joint within its limit is
//     v_t^max = min over joints j and points s of the arc of sqrt(qdd_j^max / |phi_j(s)|):
// the worst joint at the worst point of the arc.

#include "path.hpp"

namespace rig {

struct ArcSpeed {
    double v_t_max = 0;    // m/s; infinity for a collinear corner (no arc)
    int binding_joint = -1; // 0-based joint that sets it
    double binding_s = 0;   // arc length from the entry where it binds, m
};

// Worst |phi_j| found by dense sampling (every 0.1 mm, at least 64 intervals) and then a
// golden-section refinement of every sampled local maximum, so a peak between samples is not
// missed.
ArcSpeed max_tangential_velocity(const ArmGeometry &arm, const Corner &corner,
                                 const Vec3 &accel_limit);

// The most constant speed on the corner's arc at which every joint stays within its velocity
// limit: min over j, s of qd_j^max / |q'_j(s)|, found as above (infinity when every limit is).
ArcSpeed max_arc_speed_for_joint_velocity(const ArmGeometry &arm, const Corner &corner,
                                          const Vec3 &velocity_limit);

// |phi_j(s)| at arc length s of the corner's arc.
double arc_phi(const ArmGeometry &arm, const Corner &corner, int joint, double s);

} // namespace rig
