/* Hex digits: see landd_hex.h. */
#include "landd_hex.h"

int landd_hex_digit(char c)
{
    int d = -1;
    if ((c >= '0') && (c <= '9')) {
        d = (int)c - (int)'0';
    } else if ((c >= 'a') && (c <= 'f')) {
        d = ((int)c - (int)'a') + 10;
    } else if ((c >= 'A') && (c <= 'F')) {
        d = ((int)c - (int)'A') + 10;
    } else {
        /* not a hex digit */
    }
    return d;
}
