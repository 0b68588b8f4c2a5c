/* The paper's fuzzy controller in closed loop with the differential-drive robot.
 *
 * Kinematics eq. (2d), explicit Euler, dt = 0.01 s, 3000 steps (30 s) on the
 * circular path (radius 0.4 m, centre (0, 0.4), 0.1 m/s, counter-clockwise) from
 * the pose (0.01 m, 0.01 m, -0.2 rad); wheel speeds saturate at 4 pi rad/s, no dead
 * zone (set DEAD_ZONE to M_PI / 2 for the paper's). Prints the RMS of the position
 * error, taken before each step, as dynamics.metrics does.
 *
 * The controller, paper_flc.c / paper_flc.h, is exported by export.py; on a robot,
 * keep paper_flc_evaluate and controller() and feed them the measured pose. */
#include <math.h>
#include <stdio.h>

#include "paper_flc.h"

#define PI 3.14159265358979323846
#define WHEEL_RADIUS 0.035   /* r, m */
#define AXLE_LENGTH 0.12     /* b, m */
#define MAX_WHEEL_SPEED (4.0 * PI) /* rad/s */
#ifndef DEAD_ZONE
#define DEAD_ZONE 0.0        /* rad/s */
#endif
#define DT 0.01              /* s */
#define STEPS 3000
#define RADIUS 0.4           /* m */
#define SPEED 0.1            /* m/s */
#define MM_PER_M 1000.0      /* e_d enters the controller in mm */

/* An angle wrapped to (-pi, pi]. */
static double wrap(double angle)
{
    double m = fmod(PI - angle, 2.0 * PI);
    if (m < 0.0) {
        m += 2.0 * PI;
    }
    return PI - m;
}

/* The fuzzy controller: wheel speeds (wR, wL) in rad/s towards the target. */
static void controller(const double pose[3], double x_target, double y_target,
                       double wheels[2])
{
    const double dx = x_target - pose[0], dy = y_target - pose[1];
    const double distance = sqrt(dx * dx + dy * dy);
    const double bearing = (dx != 0.0 || dy != 0.0) ? atan2(dy, dx) : 0.0;
    const double heading_error = distance > 0.0 ? wrap(bearing - pose[2]) : 0.0;
    float in[paper_flc_N_INPUTS], out[paper_flc_N_OUTPUTS];
    double v, omega;
    in[paper_flc_IN_e_d] = (float)(distance * MM_PER_M);
    in[paper_flc_IN_e_theta] = (float)(heading_error * 180.0 / PI);
    paper_flc_evaluate(in, out);
    v = out[paper_flc_OUT_V] / 100.0;            /* cm/s -> m/s */
    omega = out[paper_flc_OUT_omega] * PI / 180.0; /* deg/s -> rad/s */
    wheels[0] = (v + 0.5 * AXLE_LENGTH * omega) / WHEEL_RADIUS; /* eq. (2f) */
    wheels[1] = (v - 0.5 * AXLE_LENGTH * omega) / WHEEL_RADIUS;
}

/* Saturation, then the dead zone. */
static double saturate(double w)
{
    w = w > MAX_WHEEL_SPEED ? MAX_WHEEL_SPEED : (w < -MAX_WHEEL_SPEED ? -MAX_WHEEL_SPEED : w);
    return fabs(w) < DEAD_ZONE ? 0.0 : w;
}

int main(void)
{
    double pose[3] = {0.01, 0.01, -0.2};
    double sum_sq = 0.0;
    int k;
    for (k = 0; k < STEPS; ++k) {
        const double t = k * DT;
        const double theta = -0.5 * PI + SPEED / RADIUS * t;
        const double x_ref = RADIUS * cos(theta), y_ref = RADIUS + RADIUS * sin(theta);
        const double ex = x_ref - pose[0], ey = y_ref - pose[1];
        double wheels[2], v, yaw_rate;
        sum_sq += ex * ex + ey * ey;
        controller(pose, x_ref, y_ref, wheels);
        wheels[0] = saturate(wheels[0]);
        wheels[1] = saturate(wheels[1]);
        v = 0.5 * WHEEL_RADIUS * (wheels[0] + wheels[1]); /* eq. (2d) */
        yaw_rate = WHEEL_RADIUS / AXLE_LENGTH * (wheels[0] - wheels[1]);
        pose[0] += DT * v * cos(pose[2]);
        pose[1] += DT * v * sin(pose[2]);
        pose[2] += DT * yaw_rate;
    }
    printf("circular path, %d steps of %g s: RMS position error %.6f m\n", STEPS, DT,
           sqrt(sum_sq / STEPS));
    return 0;
}
