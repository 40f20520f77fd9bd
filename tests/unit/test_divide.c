/* rig_divide_u64 (the firmware's 64-by-32-bit division) against C's own division of uint64_t:
 * the edges of both operands and a million pseudo-random pairs of every magnitude. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "rig_divide.h"

static void check(uint64_t numerator, uint32_t divisor)
{
    uint32_t remainder = 0xdeadbeefu;
    uint64_t quotient = rig_divide_u64(numerator, divisor, &remainder);
    if (quotient != numerator / divisor || remainder != numerator % divisor) {
        fail_msg("%llu / %lu: got %llu rest %lu, want %llu rest %llu",
                 (unsigned long long)numerator, (unsigned long)divisor,
                 (unsigned long long)quotient, (unsigned long)remainder,
                 (unsigned long long)(numerator / divisor),
                 (unsigned long long)(numerator % divisor));
    }
    assert_true(rig_divide_u64(numerator, divisor, NULL) == quotient);
}

static void edges_divide_exactly(void **state)
{
    (void)state;
    const uint64_t numerators[] = {0u, 1u, 2u, 0xffffffffu, 0x100000000u, 0x100000001u,
                                   (uint64_t)1 << 62, ((uint64_t)1 << 62) + 1u,
                                   UINT64_MAX - 1u, UINT64_MAX, 168000000ull * 1000000u,
                                   168000000ull * 4294967295u};
    const uint32_t divisors[] = {1u, 2u, 3u, 7u, 10u, 1000000u, 1000000000u, 0x7fffffffu,
                                 0x80000000u, 0xfffffffeu, 0xffffffffu};
    for (size_t i = 0; i < sizeof numerators / sizeof numerators[0]; i++) {
        for (size_t d = 0; d < sizeof divisors / sizeof divisors[0]; d++) {
            check(numerators[i], divisors[d]);
            check(numerators[i], divisors[d] - (divisors[d] > 1u ? 1u : 0u));
        }
    }
}

static uint64_t next(uint64_t *x) /* xorshift64 */
{
    *x ^= *x << 13;
    *x ^= *x >> 7;
    *x ^= *x << 17;
    return *x;
}

static void random_pairs_divide_exactly(void **state)
{
    (void)state;
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (int i = 0; i < 1000000; i++) {
        /* every magnitude of both: shifted right by 0..63 and 0..31 bits */
        uint64_t numerator = next(&x) >> (next(&x) % 64u);
        uint32_t divisor = (uint32_t)(next(&x) >> 32) >> (next(&x) % 32u);
        check(numerator, divisor == 0u ? 1u : divisor);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(edges_divide_exactly),
        cmocka_unit_test(random_pairs_divide_exactly),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
