#include "rig_plant.h"

#include <math.h>
#include <string.h>

#define AUGMENTED 3

typedef double matrix3[AUGMENTED][AUGMENTED];

static void multiply(const matrix3 x, const matrix3 y, matrix3 out)
{
    matrix3 product;
    for (int i = 0; i < AUGMENTED; i++) {
        for (int j = 0; j < AUGMENTED; j++) {
            double sum = 0.0;
            for (int k = 0; k < AUGMENTED; k++) {
                sum += x[i][k] * y[k][j];
            }
            product[i][j] = sum;
        }
    }
    memcpy(out, product, sizeof product);
}

static double max_row_sum(const matrix3 m)
{
    double largest = 0.0;
    for (int i = 0; i < AUGMENTED; i++) {
        double sum = fabs(m[i][0]) + fabs(m[i][1]) + fabs(m[i][2]);
        largest = sum > largest ? sum : largest;
    }
    return largest;
}

/* e^M by scaling and squaring: halve M until its norm is below 1/2, where 18 Taylor terms
 * are exact to double precision, then square back. */
static void exponential(const matrix3 m, matrix3 out)
{
    int squarings = 0;
    double scale = 1.0;
    while (max_row_sum(m) * scale > 0.5 && squarings < 60) {
        scale *= 0.5;
        squarings++;
    }
    matrix3 scaled, term, sum;
    for (int i = 0; i < AUGMENTED; i++) {
        for (int j = 0; j < AUGMENTED; j++) {
            scaled[i][j] = m[i][j] * scale;
            term[i][j] = i == j ? 1.0 : 0.0;
            sum[i][j] = term[i][j];
        }
    }
    for (int n = 1; n <= 18; n++) {
        multiply(term, scaled, term);
        for (int i = 0; i < AUGMENTED; i++) {
            for (int j = 0; j < AUGMENTED; j++) {
                term[i][j] /= (double)n;
                sum[i][j] += term[i][j];
            }
        }
    }
    for (int s = 0; s < squarings; s++) {
        multiply(sum, sum, sum);
    }
    memcpy(out, sum, sizeof sum);
}

void rig_plant_discretise(const double a[2][2], const double b[2], double period_s,
                          rig_plant_step *step)
{
    /* exp([[A, B], [0, 0]] T) = [[Phi, Gamma], [0, 1]]. */
    matrix3 m = {{a[0][0] * period_s, a[0][1] * period_s, b[0] * period_s},
                 {a[1][0] * period_s, a[1][1] * period_s, b[1] * period_s},
                 {0.0, 0.0, 0.0}};
    matrix3 e;
    exponential(m, e);
    for (int i = 0; i < 2; i++) {
        step->phi[i][0] = e[i][0];
        step->phi[i][1] = e[i][1];
        step->gamma[i] = e[i][2];
    }
}

static int positive(double x)
{
    return isfinite(x) && x > 0.0;
}

int rig_plant_init(rig_plant *plant, double kp, double kv, double period_s, double position)
{
    if (!positive(kp) || !positive(kv) || !positive(period_s) || !isfinite(position)) {
        return -1;
    }
    memset(plant, 0, sizeof *plant);
    plant->kp = kp;
    plant->kv = kv;
    plant->position = position;
    /* Full cascade, eq. (4): theta'' = Kp Kv (u - theta) - Kv theta'. */
    const double cascade_a[2][2] = {{0.0, 1.0}, {-kp * kv, -kv}};
    const double cascade_b[2] = {0.0, kp * kv};
    rig_plant_discretise(cascade_a, cascade_b, period_s, &plant->position_loop);
    /* Velocity loop alone: theta'' = Kv (w - theta'). */
    const double velocity_a[2][2] = {{0.0, 1.0}, {0.0, -kv}};
    const double velocity_b[2] = {0.0, kv};
    rig_plant_discretise(velocity_a, velocity_b, period_s, &plant->velocity_loop);
    return 0;
}

static void advance(rig_plant *plant, const rig_plant_step *step, double input)
{
    double x0 = plant->position;
    double x1 = plant->velocity;
    plant->position = step->phi[0][0] * x0 + step->phi[0][1] * x1 + step->gamma[0] * input;
    plant->velocity = step->phi[1][0] * x0 + step->phi[1][1] * x1 + step->gamma[1] * input;
}

void rig_plant_step_position(rig_plant *plant, double u)
{
    advance(plant, &plant->position_loop, u);
}

void rig_plant_step_velocity(rig_plant *plant, double w)
{
    advance(plant, &plant->velocity_loop, w);
}
