/* Compiled for the target only, never linked: each array's size, read back from the
 * object's symbol table (arm-none-eabi-nm -S), is the size of one struct on the target. */
#include "landd.h"

char bench_sizeof_landd_t[sizeof(landd_t)];
char bench_sizeof_landd_inputs_t[sizeof(landd_inputs_t)];
char bench_sizeof_landd_output_t[sizeof(landd_output_t)];
