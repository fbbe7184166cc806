/* The host programs' hex digits: see hex.h. */
#include "hex.h"

int host_hex_digit(char c)
{
    if ((c >= '0') && (c <= '9')) {
        return c - '0';
    }
    if ((c >= 'a') && (c <= 'f')) {
        return (c - 'a') + 10;
    }
    return ((c >= 'A') && (c <= 'F')) ? ((c - 'A') + 10) : -1;
}
