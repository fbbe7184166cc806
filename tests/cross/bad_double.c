/* Must fail scripts/cross/check-no-double (make cross checks that the check still bites):
 * the former landd_dwell_us() arithmetic, which pulled __aeabi_f2d, __aeabi_dmul and
 * __aeabi_d2ulz into the M4 image. */
#include <stdint.h>

uint64_t bad_double_dwell_us(float s);
uint64_t bad_double_dwell_us(float s)
{
    return (uint64_t)((double)s * 1e6);
}
