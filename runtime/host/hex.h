/* The one hex-digit parser of the host programs: candump lines (tools/candump_line.c) and the
 * parameter file's CRC line (params_file.c) read their hex through it. */
#ifndef LANDD_HOST_HEX_H
#define LANDD_HOST_HEX_H

/* The value of one hex digit (0-9, a-f, A-F), or -1 for any other character. */
int host_hex_digit(char c);

#endif /* LANDD_HOST_HEX_H */
