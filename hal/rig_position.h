#ifndef RIG_POSITION_H
#define RIG_POSITION_H

/* The tick's numbers (docs/runtime.md, "Numbers"). The Cortex-M4F's FPU is single precision
 * only, so the tick must not compute in double (every double operation is a libgcc routine).
 * float32 absolute radians are not exact enough: at 3 rad their step is 2.4e-7 rad, which in
 * a second difference at 1 ms is 0.2 rad/s^2 of noise. So:
 *   - absolute positions are rig_pos, signed Q32 fixed point: 2^-32 rad (2.3e-10 rad) a step.
 *     Conversions saturate at +/-2^28 rad (RIG_POS_MAX), so that the tick's sums of a few
 *     positions (a second difference: four) never overflow int64. Sums and differences are
 *     exact;
 *   - what is small, a difference of two positions, an increment, a gain, a limit, is float32:
 *     the difference is taken in int64 first, then converted, so float's relative rounding
 *     (6e-8) applies to the small number, never to the absolute position.
 * Conversions from and to double (the taught data on disk, the Linux HALs' physics, reports)
 * are made outside the tick: at init, in push_sample, in the back-ends, in the main loop. The
 * float conversions below use only what the FPU does itself (VCVT between float32 and 32-bit
 * integers), never a 64-bit conversion routine. The tick takes |x| of a float32 as fabsf, the
 * FPU's VABS (x < 0 ? -x : x is a compare and a branch at -Os); the two differ only in the
 * sign of -0 and of a NaN, which no comparison tells apart. */

#include <math.h>
#include <stdint.h>

typedef int64_t rig_pos;

#define RIG_POS_ONE_RAD 4294967296.0 /* 2^32: rig_pos per radian */
#define RIG_POS_RAD_F (1.0f / 4294967296.0f) /* radians per rig_pos, float32 (2^-32, exact) */
/* The largest magnitude a conversion gives (2^28 rad), and what a non-number becomes: an end
 * of the range, which every position check refuses. */
#define RIG_POS_MAX ((rig_pos)1 << 60)
#define RIG_POS_MIN (-RIG_POS_MAX)

/* Radians (double) to rig_pos, rounded to nearest; saturated outside the range, -inf/NaN to
 * RIG_POS_MIN, +inf to RIG_POS_MAX. Not for the tick: it computes in double. */
static inline rig_pos rig_pos_from_rad(double rad)
{
    double q = rad * RIG_POS_ONE_RAD;
    if (!(q > (double)RIG_POS_MIN)) return RIG_POS_MIN; /* NaN too */
    if (!(q < (double)RIG_POS_MAX)) return RIG_POS_MAX;
    return (rig_pos)(q >= 0.0 ? q + 0.5 : q - 0.5);
}

/* rig_pos to radians, double. Not for the tick. */
static inline double rig_pos_to_rad(rig_pos q)
{
    return (double)q / RIG_POS_ONE_RAD;
}

/* A difference of positions (or a position), as float32 radians, converted by the FPU alone
 * (VCVT from a 32-bit integer), so it costs a few instructions and no library call; relative
 * error one float32 rounding (6e-8) of the result. Below 0.5 rad, the usual case (an
 * increment, a following error, a second difference), one conversion; above, the whole
 * radians and the fraction apart. */
static inline float rig_pos_delta_f(rig_pos d)
{
    /* d fits int32_t: on the M4 one compare of the high word with the low word's sign, where
     * a range test on int64 is six. -2^31 included, which the split below converts to the
     * same -0.5 exactly. */
    if ((int32_t)d == d) {
        return (float)(int32_t)d * RIG_POS_RAD_F;
    }
    /* |d| >= 0.5 rad: the fraction's own rounding (2^-24 of a radian) is relative 1e-7 */
    int32_t high = (int32_t)(d >> 32);                    /* whole radians, rounded down */
    uint32_t low = (uint32_t)((uint64_t)d & 0xffffffffu); /* the rest, in 2^-32 rad */
    return (float)high + (float)low * RIG_POS_RAD_F;
}

/* float32 radians (an increment, a correction) to rig_pos, rounded to nearest: the whole
 * radians and the fraction converted apart by VCVT (which truncates; the rest is rounded
 * here), so the result is within 2^-33 rad plus float32's own rounding of rad. For
 * |rad| < 2^28, which the caller has checked (rig_pos_from_f checks it). */
static inline rig_pos rig_pos_from_f_within(float rad)
{
    int32_t whole = (int32_t)rad;        /* toward zero */
    float fraction = rad - (float)whole; /* exact: |fraction| < 1 */
    float magnitude = fabsf(fraction) * 4294967296.0f; /* exact; fabsf is VABS */
    uint32_t steps = (uint32_t)magnitude; /* < 2^32; truncated */
    /* exact: at or above 2^24, magnitude is a whole number, and steps is it */
    float rest = magnitude - (float)steps;
    rig_pos rounded = (rig_pos)steps + (rest >= 0.5f ? 1 : 0);
    return (rig_pos)whole * 4294967296 + (fraction < 0.0f ? -rounded : rounded);
}

/* The same for any float: saturated at +/-2^28 rad, NaN gives 0. */
static inline rig_pos rig_pos_from_f(float rad)
{
    if (!(rad > -268435456.0f && rad < 268435456.0f)) {
        return rad > 0.0f ? RIG_POS_MAX : (rad < 0.0f ? RIG_POS_MIN : 0);
    }
    return rig_pos_from_f_within(rad);
}

#endif
