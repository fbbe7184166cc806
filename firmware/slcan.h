/*
 * SLCAN, the Lawicel ASCII protocol of USB-CAN adapters (CANable, slcand, python-can's
 * "slcan" interface), as the firmware's CAN link: pure code, no hardware, host-tested
 * (tests/firmware/test_slcan.c).
 *
 * Lines end in CR (LF is taken as well); an empty line is ignored. Commands understood:
 *   tIIILDD..  standard data frame (3 hex ID, DLC 0-8, 2 hex a byte)   reply "z\r"
 *   TIIIIIIIILDD..  extended data frame (8 hex ID up to 1FFFFFFF)     reply "Z\r"
 *   rIIIL / RIIIIIIIIL  remote frames                                 reply "z\r" / "Z\r"
 *   O, L, C    open, open listen-only, close the channel              reply "\r"
 *   S0-S8      bit rate (only while closed; a UART link has none)     reply "\r"
 *   V, v, N    hardware/firmware version, serial number
 *   F          status flags (bit 3: data overrun since the last F)
 *   Z0, Z1     time stamps off / on (only off is supported)
 * Vendor extensions (firmware/README.md): lines starting with '@' (a clock, 16 hex µs) or
 * '!' (replay mode, configuration, status) are handed to the caller as they are.
 * An error is answered with BEL ("\a"). Every line that is not a valid command is
 * dropped and counted under one cause (slcan_bad_t); a line longer than SLCAN_LINE_MAX
 * is dropped whole, however long, and so is a line in which the UART lost a byte
 * (slcan_rx_lost) or one that holds a NUL byte (no SLCAN line does).
 */
#ifndef LANDD_FW_SLCAN_H
#define LANDD_FW_SLCAN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "node_port.h"

#define SLCAN_LINE_MAX 80u /* the longest frame line is 26; vendor lines carry up to 64 hex */

typedef enum {
    SLCAN_BAD_NONE = 0,
    SLCAN_BAD_UNKNOWN,  /* no such command, or a command with trailing characters */
    SLCAN_BAD_HEX,      /* a character that is not a hex digit where one belongs */
    SLCAN_BAD_LENGTH,   /* DLC above 8, or not as many data bytes as the DLC says */
    SLCAN_BAD_ID,       /* a standard ID above 0x7FF, an extended one above 0x1FFFFFFF */
    SLCAN_BAD_OVERLONG, /* a line longer than SLCAN_LINE_MAX */
    SLCAN_BAD_LOST,     /* a line in which the UART lost bytes */
    SLCAN_BAD_NUL,      /* a line with a NUL byte in it: a bad line from the host, no loss */
    SLCAN_BAD_N_CAUSES
} slcan_bad_t;

typedef enum {
    SLCAN_CMD_FRAME = 0,
    SLCAN_CMD_OPEN,
    SLCAN_CMD_LISTEN,
    SLCAN_CMD_CLOSE,
    SLCAN_CMD_BITRATE,  /* arg: 0-8 */
    SLCAN_CMD_VERSION,  /* V */
    SLCAN_CMD_FW_VERSION, /* v */
    SLCAN_CMD_SERIAL,   /* N */
    SLCAN_CMD_FLAGS,    /* F */
    SLCAN_CMD_TIMESTAMP, /* arg: 0 or 1 */
    SLCAN_CMD_CLOCK,    /* '@': clock_us */
    SLCAN_CMD_VENDOR    /* '!': text (after the '!'), text_len */
} slcan_cmd_kind_t;

typedef struct {
    slcan_cmd_kind_t kind;
    node_frame_t frame; /* FRAME: t_us left 0 for the caller to stamp */
    unsigned arg;
    uint64_t clock_us;
    const char *text;
    size_t text_len;
} slcan_cmd_t;

/* Line assembly from a byte stream, and the drop counters of every cause. */
typedef struct {
    char buf[SLCAN_LINE_MAX + 1u];
    size_t len;
    slcan_bad_t discarding; /* NONE, or why the rest of this line is being dropped */
    uint32_t bad[SLCAN_BAD_N_CAUSES];
    uint32_t lines; /* complete lines handed out */
} slcan_rx_t;

void slcan_rx_init(slcan_rx_t *rx);

typedef enum {
    SLCAN_RX_MORE = 0, /* the line goes on */
    SLCAN_RX_LINE,     /* a line is complete: *line (NUL-terminated, in rx) and *len, valid
                          until the next call */
    SLCAN_RX_DROPPED   /* an overlong or damaged line ended: counted, to be answered BEL */
} slcan_rx_result_t;

/* One received byte. */
slcan_rx_result_t slcan_rx_byte(slcan_rx_t *rx, uint8_t b, const char **line, size_t *len);

/* The UART lost bytes before the next one: the line they fall in is dropped (LOST). */
void slcan_rx_lost(slcan_rx_t *rx);

/* Parses one complete line (without its CR). Returns NONE and fills cmd, or the cause. */
slcan_bad_t slcan_parse(const char *line, size_t len, slcan_cmd_t *cmd);

/* Parses a line and, when it is bad, counts it in rx (the caller answers BEL). */
slcan_bad_t slcan_parse_counted(slcan_rx_t *rx, const char *line, size_t len, slcan_cmd_t *cmd);

/* "tIIILDD..\r" (or T/r/R) for f into buf; returns the length, 0 when cap is too small
 * (SLCAN_FRAME_MAX always fits) or the frame cannot be expressed (len > 8). */
#define SLCAN_FRAME_MAX 28u
size_t slcan_encode_frame(const node_frame_t *f, char *buf, size_t cap);

/* Hex helpers shared with the vendor extensions: n digits of v, most significant first. */
void slcan_put_hex(char *out, uint64_t v, unsigned n);
bool slcan_get_hex(const char *s, unsigned n, uint64_t *v);

const char *slcan_bad_name(slcan_bad_t b);

#endif
