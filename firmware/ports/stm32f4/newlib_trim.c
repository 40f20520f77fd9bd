/* Flash the image need not carry: replacements for newlib routines that no valid device
 * record can reach, linked ahead of libm so that its larger versions stay out of the image
 * (docs/firmware.md, "Numbers on the M4F"). Each keeps every result the image can compute
 * bit-identical to newlib's, so the compensator designed at boot is still the host's.
 *
 * __kernel_rem_pio2: fdlibm's argument reduction for |x| >= 2^19 pi/2 (823,550 rad), with
 * floor and scalbn behind it, 2.7 KB. cos() reaches it only through __ieee754_rem_pio2 with
 * such an x. The only cos the image calls is the matched design's cos(omega T) for a complex
 * pair of servo poles (rig_compensator.c), with omega <= sqrt(kp kv) <= 1e5 1/s and
 * T <= 1 s (rig_device_config_check's ranges): below 1e5 rad, where __ieee754_rem_pio2
 * reduces by itself. Should a caller ever pass more, this gives NaN, which the design's
 * finiteness check refuses (a device record refused at boot), instead of a wrong number.
 * The prototype is fdlibm's (newlib's libm/math/k_rem_pio2.c). */
#include <stdint.h>

int __kernel_rem_pio2(double *x, double *y, int e0, int nx, int prec, const int32_t *ipio2);

int __kernel_rem_pio2(double *x, double *y, int e0, int nx, int prec, const int32_t *ipio2)
{
    (void)x;
    (void)e0;
    (void)nx;
    (void)ipio2;
    /* prec 2 (double precision, what __ieee754_rem_pio2 asks): y[0] + y[1] is the result */
    y[0] = __builtin_nan("");
    if (prec > 0) y[1] = __builtin_nan("");
    return 0;
}
