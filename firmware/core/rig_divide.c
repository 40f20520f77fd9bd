#include "rig_divide.h"

#include <stddef.h>

/* The high word by UDIV, then the low word one bit at a time (schoolbook long division in
 * base 2): the partial remainder stays below 2 divisor, so it fits 33 bits. */
uint64_t rig_divide_u64(uint64_t numerator, uint32_t divisor, uint32_t *remainder)
{
    uint32_t high = (uint32_t)(numerator >> 32);
    uint32_t low = (uint32_t)numerator;
    uint32_t quotient_high = high / divisor;
    uint64_t rest = high % divisor;
    uint32_t quotient_low = 0;
    for (int bit = 31; bit >= 0; bit--) {
        rest = (rest << 1) | ((low >> bit) & 1u);
        if (rest >= divisor) {
            rest -= divisor;
            quotient_low |= 1u << bit;
        }
    }
    if (remainder != NULL) {
        *remainder = (uint32_t)rest;
    }
    return ((uint64_t)quotient_high << 32) | quotient_low;
}
