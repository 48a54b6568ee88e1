/*
 * Text for the firmware's output without printf (keeps a Cortex-M0 image
 * small and free of newlib's floating-point formatting): a line is built
 * in an fw_text_t and written with text_line. Shared by main.c and
 * panel_main.c.
 */
#ifndef FIXEL_FW_TEXT_H
#define FIXEL_FW_TEXT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef struct fw_text {
    char buf[200];
    size_t n;
} fw_text_t;

static inline void text_str(fw_text_t *t, const char *s)
{
    while (*s && t->n + 1 < sizeof t->buf)
        t->buf[t->n++] = *s++;
    t->buf[t->n] = '\0';
}

static inline void text_u64(fw_text_t *t, uint64_t v)
{
    char d[21];
    size_t k = sizeof d - 1;
    d[k] = '\0';
    do {
        d[--k] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v);
    text_str(t, d + k);
}

static inline void text_int(fw_text_t *t, long v)
{
    if (v < 0) {
        text_str(t, "-");
        text_u64(t, (uint64_t)(-(v + 1)) + 1u);
    } else {
        text_u64(t, (uint64_t)v);
    }
}

/* Ends the line, writes it to f, empties t. */
static inline void text_line(fw_text_t *t, FILE *f)
{
    text_str(t, "\n");
    fputs(t->buf, f);
    t->n = 0;
    t->buf[0] = '\0';
}

#endif
