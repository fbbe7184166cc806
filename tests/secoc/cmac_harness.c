/* AES-128-CMAC over stdin/stdout for tests/secoc/test_cmac_vs_cryptography.py: each line
 * "KEY MSG" (hex; MSG may be "-" for the empty message) gives one line, the 16-byte MAC in
 * hex. A malformed line ends the run with status 2. */
#include <stdio.h>
#include <string.h>

#include "landd_cmac.h"

#define MAX_MSG 1024u
#define LINE_MAX_LEN (2u * (LANDD_AES_KEY_LEN + MAX_MSG) + 8u)

static int unhex(const char *s, size_t chars, unsigned char *out)
{
    for (size_t i = 0; i < chars / 2u; i++) {
        unsigned v = 0;
        if (sscanf(&s[2u * i], "%2x", &v) != 1) {
            return -1;
        }
        out[i] = (unsigned char)v;
    }
    return 0;
}

int main(void)
{
    static char line[LINE_MAX_LEN];
    static unsigned char msg[MAX_MSG];
    while (fgets(line, sizeof(line), stdin) != NULL) {
        char *sp = strchr(line, ' ');
        if (sp == NULL) {
            return 2;
        }
        *sp = '\0';
        char *m = sp + 1;
        m[strcspn(m, "\r\n")] = '\0';
        const size_t mchars = (strcmp(m, "-") == 0) ? 0u : strlen(m);
        unsigned char key[LANDD_AES_KEY_LEN];
        if ((strlen(line) != 2u * LANDD_AES_KEY_LEN) || ((mchars % 2u) != 0u) || (mchars / 2u > MAX_MSG) ||
            (unhex(line, 2u * LANDD_AES_KEY_LEN, key) != 0) || (unhex(m, mchars, msg) != 0)) {
            return 2;
        }
        landd_cmac_key_t k;
        (void)landd_cmac_init(&k, key, NULL);
        unsigned char mac[LANDD_AES_BLOCK];
        landd_cmac(&k, msg, mchars / 2u, mac);
        for (unsigned i = 0; i < LANDD_AES_BLOCK; i++) {
            printf("%02x", mac[i]);
        }
        putchar('\n');
    }
    return 0;
}
