/* cppcheck 2.10's MISRA addon reports 10.4 for g() but not for h(), though in both the
 * conditional's operands are essentially Boolean: the generated vehicle expressions have
 * this shape (scripts/lint/misra-deviations.xml). */
#include <stdbool.h>
#include <stdint.h>
bool g(uint64_t x, bool c);
bool h(uint64_t x, bool c);
bool g(uint64_t x, bool c) { return c ? ((x & 1u) != 0u) : (((x & 2u) != 0u) && ((x & 4u) != 0u)); }
bool h(uint64_t x, bool c) { return c ? ((x & 1u) != 0u) : ((x & 2u) != 0u); }
