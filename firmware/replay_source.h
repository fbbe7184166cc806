/*
 * A replay's SLCAN stream from memory instead of the UART.
 *
 * QEMU's CMSDK UART holds one received byte and takes the next only when QEMU's main loop
 * next looks at the character backend (the model does not ask for more input when the
 * byte is read): about 100 µs a byte here, 30 s for a 20-second scripted flight. So
 * build/firmware/replay hands QEMU the whole stream as a file loaded into PSRAM at
 * __replay_start (-device loader), behind a header, and the firmware reads its lines from
 * there with the same line assembly and commands as from the UART (slcan.c, main.c); its
 * output still goes out over the UART. Header: magic "LDRP", then the length (u32 LE).
 */
#ifndef LANDD_FW_REPLAY_SOURCE_H
#define LANDD_FW_REPLAY_SOURCE_H

#include <stdbool.h>
#include <stdint.h>

/* At boot: whether a stream is there (then the next bytes come from it). */
bool replay_source_init(void);

/* The next byte of the stream; false once it is used up. */
bool replay_source_getc(uint8_t *b);

#endif
