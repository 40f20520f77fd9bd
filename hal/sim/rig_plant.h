#ifndef RIG_PLANT_H
#define RIG_PLANT_H

/* One joint under a PI servo, eq. (4) with the erratum applied:
 *     Theta(s) / U(s) = Kp Kv / (s^2 + Kv s + Kp Kv).
 * The velocity loop alone is Kv / (s + Kv) from the velocity command w to the joint speed;
 * the position loop w = Kp (u - theta) closes around it.
 *
 * The input is held constant over each period (zero-order hold, as a DAC or a drive's cyclic
 * setpoint holds it), and the state is advanced by the exact discretisation of that linear
 * system: x[k+1] = Phi x[k] + Gamma input[k], Phi = e^(A T), Gamma = int_0^T e^(A s) ds B,
 * computed once from the augmented matrix exponential. No integration error, whatever T. */

typedef struct rig_plant_step {
    double phi[2][2];
    double gamma[2];
} rig_plant_step;

typedef struct rig_plant {
    double kp; /* 1/s */
    double kv; /* 1/s */
    double position; /* rad */
    double velocity; /* rad/s */
    rig_plant_step position_loop; /* input u, rad: the full cascade of eq. (4) */
    rig_plant_step velocity_loop; /* input w, rad/s: the velocity loop alone */
} rig_plant;

/* Returns 0, or -1 if a gain or the period is not a positive finite number. */
int rig_plant_init(rig_plant *plant, double kp, double kv, double period_s, double position);

/* One period with the position setpoint u held (the drive closes both loops). */
void rig_plant_step_position(rig_plant *plant, double u);

/* One period with the velocity command w held (the amplifier closes the velocity loop). */
void rig_plant_step_velocity(rig_plant *plant, double w);

/* The exact discretisation of dx/dt = A x + B v over period_s (exposed for tests). */
void rig_plant_discretise(const double a[2][2], const double b[2], double period_s,
                          rig_plant_step *step);

#endif
