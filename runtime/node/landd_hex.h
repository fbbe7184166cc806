/* The one hex-digit parser: the firmware's SLCAN lines (firmware/slcan.c), the host
 * programs' candump lines (tools/candump_line.c) and the parameter file's CRC line
 * (runtime/host/params_file.c) read their hex through it. Portable C11, no OS calls. */
#ifndef LANDD_HEX_H
#define LANDD_HEX_H

#ifdef __cplusplus
extern "C" {
#endif

/* The value of one hex digit (0-9, a-f, A-F), or -1 for any other character. */
int landd_hex_digit(char c);

#ifdef __cplusplus
}
#endif

#endif /* LANDD_HEX_H */
