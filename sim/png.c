/*
 * PNG and PPM files for the host side (see png.h). Written for this
 * project from RFC 1950 (zlib), RFC 1951 (deflate) and the PNG
 * specification (ISO 15948); no external library.
 *
 * Encoder: each row gets the filter (none, sub, up, average, paeth) whose
 * output has the smallest sum of absolute values as signed bytes; the
 * filtered stream is cut into pieces of at most 65535 bytes, each LZ77-
 * matched (hash chains over the 32 KB window, one-step lazy matching)
 * and written as a fixed-Huffman block, or as a stored block when that is
 * smaller. Matches may reach back into earlier pieces.
 *
 * Decoder: the IDAT chunks are joined, inflated into a buffer of exactly
 * the size the header implies (anything more or less is an error), the
 * Adler-32 checked, the rows unfiltered and converted to RGB. Huffman
 * codes are decoded through one table of 2^maxlen entries per code.
 */
#include "png.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ------------------------------------------------------------------ */
/* Errors                                                              */

__attribute__((format(printf, 2, 3))) static int fail(img_error_t *err, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* Put "PREFIX: " in front of the message already in err. */
static int fail_prefix(img_error_t *err, const char *prefix)
{
    if (err) {
        /* truncation is fine: a shortened message is still a message */
        img_error_t tmp = *err;
        size_t cap = sizeof err->message - 1, n = strlen(prefix), m = strlen(tmp.message);
        n = n < cap ? n : cap;
        memcpy(err->message, prefix, n);
        if (cap - n >= 2) {
            memcpy(err->message + n, ": ", 2);
            n += 2;
            m = m < cap - n ? m : cap - n;
            memcpy(err->message + n, tmp.message, m);
            n += m;
        }
        err->message[n] = '\0';
    }
    return -1;
}

/* ------------------------------------------------------------------ */
/* Checksums                                                           */

static uint32_t crc_table[256];
static int crc_table_ready;

static void crc_table_init(void)
{
    for (uint32_t n = 0; n < 256; n++) {
        uint32_t c = n;
        for (int k = 0; k < 8; k++)
            c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc_table[n] = c;
    }
    crc_table_ready = 1;
}

uint32_t png_crc32(uint32_t crc, const void *data, size_t len)
{
    const uint8_t *p = data;
    if (!crc_table_ready)
        crc_table_init();
    crc = ~crc;
    for (size_t i = 0; i < len; i++)
        crc = crc_table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

uint32_t png_adler32(uint32_t adler, const void *data, size_t len)
{
    const uint8_t *p = data;
    uint32_t a = adler & 0xFFFFu, b = adler >> 16;
    while (len > 0) {
        /* 5552 is the largest n with 255 n (n + 1) / 2 + (n + 1) (65520) < 2^32:
         * b cannot overflow before the reduction. */
        size_t n = len < 5552 ? len : 5552;
        len -= n;
        while (n--) {
            a += *p++;
            b += a;
        }
        a %= 65521u;
        b %= 65521u;
    }
    return (b << 16) | a;
}

/* ------------------------------------------------------------------ */
/* Growable output buffer                                              */

typedef struct buf {
    uint8_t *p;
    size_t len, cap;
    int failed;     /* an allocation failed: everything after is dropped */
} buf_t;

static int buf_reserve(buf_t *b, size_t extra)
{
    if (b->failed)
        return -1;
    if (extra > SIZE_MAX - b->len) {
        b->failed = 1;
        return -1;
    }
    if (b->len + extra <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + extra) {
        if (cap > SIZE_MAX / 2) {
            cap = b->len + extra;
            break;
        }
        cap *= 2;
    }
    uint8_t *p = realloc(b->p, cap);
    if (!p) {
        b->failed = 1;
        return -1;
    }
    b->p = p;
    b->cap = cap;
    return 0;
}

static void buf_put(buf_t *b, const void *data, size_t n)
{
    if (n == 0 || buf_reserve(b, n) != 0)
        return;
    memcpy(b->p + b->len, data, n);
    b->len += n;
}

static void buf_byte(buf_t *b, uint8_t v)
{
    if (buf_reserve(b, 1) != 0)
        return;
    b->p[b->len++] = v;
}

static void put_be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

static uint32_t get_be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static void buf_be32(buf_t *b, uint32_t v)
{
    uint8_t t[4];
    put_be32(t, v);
    buf_put(b, t, 4);
}

/* ------------------------------------------------------------------ */
/* Deflate tables (RFC 1951, 3.2.5)                                    */

static const uint16_t len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,
                                      15, 17, 19, 23, 27, 31, 35, 43, 51,  59,
                                      67, 83, 99, 115, 131, 163, 195, 227, 258};
static const uint8_t len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                      2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
static const uint16_t dist_base[30] = {1,    2,    3,    4,    5,    7,     9,     13,
                                       17,   25,   33,   49,   65,   97,    129,   193,
                                       257,  385,  513,  769,  1025, 1537,  2049,  3073,
                                       4097, 6145, 8193, 12289, 16385, 24577};
static const uint8_t dist_extra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                       6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

/* Fixed literal/length code lengths (RFC 1951, 3.2.6). */
static unsigned fixed_lit_len(unsigned sym)
{
    return sym < 144 ? 8 : sym < 256 ? 9 : sym < 280 ? 7 : 8;
}

static uint32_t reverse_bits(uint32_t code, unsigned n)
{
    uint32_t r = 0;
    for (unsigned i = 0; i < n; i++) {
        r = (r << 1) | (code & 1u);
        code >>= 1;
    }
    return r;
}

/* ------------------------------------------------------------------ */
/* Deflate encoder                                                     */

#define WSIZE 32768u
#define WMASK (WSIZE - 1u)
#define HASH_BITS 15
#define MIN_MATCH 3
#define MAX_MATCH 258
#define MAX_CHAIN 128       /* candidates tried per position */
#define LAZY_GOOD 64        /* a match this long is taken without the lazy look-ahead */
#define PIECE_MAX 65535u    /* input bytes per block: a stored block's limit */
#define NO_POS SIZE_MAX

typedef struct token {
    uint16_t v;     /* literal byte (dist == 0) or match length 3..258 */
    uint16_t dist;  /* 0 for a literal, else 1..32768 */
} token_t;

typedef struct bitwriter {
    buf_t *out;
    uint64_t acc;
    unsigned n;     /* bits in acc, < 8 between calls */
} bitwriter_t;

static void bw_put(bitwriter_t *w, uint32_t v, unsigned nbits)
{
    w->acc |= (uint64_t)v << w->n;
    w->n += nbits;
    while (w->n >= 8) {
        buf_byte(w->out, (uint8_t)w->acc);
        w->acc >>= 8;
        w->n -= 8;
    }
}

static void bw_flush(bitwriter_t *w)
{
    if (w->n > 0)
        bw_put(w, 0, 8 - w->n);
}

typedef struct deflater {
    const uint8_t *in;
    size_t n;
    size_t head[1u << HASH_BITS];
    size_t prev[WSIZE];
    uint16_t lit_code[288];     /* fixed codes, bit-reversed for LSB-first output */
    uint8_t len_code[MAX_MATCH + 1];   /* length -> index into len_base */
    token_t tokens[PIECE_MAX];
} deflater_t;

static unsigned hash3(const uint8_t *p)
{
    uint32_t v = (uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2];
    return (unsigned)((v * 2654435761u) >> (32 - HASH_BITS));
}

static void df_insert(deflater_t *d, size_t i)
{
    if (i + MIN_MATCH > d->n)
        return;
    unsigned h = hash3(d->in + i);
    d->prev[i & WMASK] = d->head[h];
    d->head[h] = i;
}

/* Longest match for position i not reaching past end. The chain holds
 * only earlier positions and each link points further back, so it ends
 * at the window edge: prev[c & WMASK] is overwritten only by c + WSIZE,
 * which is inserted after the window has moved past c. */
static unsigned df_match(const deflater_t *d, size_t i, size_t end, unsigned *dist_out)
{
    size_t avail = end - i;
    unsigned maxlen = avail < MAX_MATCH ? (unsigned)avail : MAX_MATCH;
    unsigned best = 0;
    if (maxlen < MIN_MATCH)
        return 0;
    size_t c = d->head[hash3(d->in + i)];
    const uint8_t *s = d->in + i;
    for (int chain = MAX_CHAIN; c != NO_POS && i - c <= WSIZE && chain > 0; chain--) {
        const uint8_t *m = d->in + c;
        if (m[best] == s[best] && m[0] == s[0] && m[1] == s[1]) {
            unsigned len = 2;
            while (len < maxlen && m[len] == s[len])
                len++;
            if (len > best) {
                best = len;
                *dist_out = (unsigned)(i - c);
                if (len >= maxlen)
                    break;
            }
        }
        c = d->prev[c & WMASK];
    }
    return best >= MIN_MATCH ? best : 0;
}

static unsigned dist_code(unsigned dist)
{
    unsigned c = 29;
    while (dist_base[c] > dist)
        c--;
    return c;
}

static uint64_t token_bits(const deflater_t *d, token_t t)
{
    if (t.dist == 0)
        return fixed_lit_len(t.v);
    unsigned lc = d->len_code[t.v];
    return fixed_lit_len(257 + lc) + len_extra[lc] + 5u + dist_extra[dist_code(t.dist)];
}

static void put_fixed_sym(bitwriter_t *w, const deflater_t *d, unsigned sym)
{
    bw_put(w, d->lit_code[sym], fixed_lit_len(sym));
}

static void df_write_fixed(bitwriter_t *w, const deflater_t *d, size_t ntok, int final)
{
    bw_put(w, final ? 1u : 0u, 1);
    bw_put(w, 1, 2);    /* BTYPE 01: fixed Huffman */
    for (size_t k = 0; k < ntok; k++) {
        token_t t = d->tokens[k];
        if (t.dist == 0) {
            put_fixed_sym(w, d, t.v);
            continue;
        }
        unsigned lc = d->len_code[t.v];
        put_fixed_sym(w, d, 257 + lc);
        bw_put(w, t.v - len_base[lc], len_extra[lc]);
        unsigned dc = dist_code(t.dist);
        bw_put(w, reverse_bits(dc, 5), 5);
        bw_put(w, t.dist - dist_base[dc], dist_extra[dc]);
    }
    put_fixed_sym(w, d, 256);
}

static void df_write_stored(bitwriter_t *w, const uint8_t *p, size_t n, int final)
{
    bw_put(w, final ? 1u : 0u, 1);
    bw_put(w, 0, 2);    /* BTYPE 00: stored */
    bw_flush(w);
    bw_put(w, (uint32_t)n, 16);
    bw_put(w, (uint32_t)n ^ 0xFFFFu, 16);
    buf_put(w->out, p, n);
}

/* Tokens of in[start, end): one-step lazy matching. Every position is
 * inserted into the hash chains exactly once, in order. */
static size_t df_tokens(deflater_t *d, size_t start, size_t end)
{
    size_t ntok = 0;
    unsigned prev_len = 0, prev_dist = 0;
    int have_prev = 0;
    for (size_t i = start; i < end; i++) {
        unsigned cur_dist = 0, cur_len = 0;
        if (!(have_prev && prev_len >= LAZY_GOOD))
            cur_len = df_match(d, i, end, &cur_dist);
        df_insert(d, i);
        if (have_prev && prev_len >= MIN_MATCH && cur_len <= prev_len) {
            /* the match found at i - 1 wins: it covers i - 1 .. i + prev_len - 2 */
            d->tokens[ntok].v = (uint16_t)prev_len;
            d->tokens[ntok].dist = (uint16_t)prev_dist;
            ntok++;
            for (size_t k = i + 1; k < i - 1 + prev_len; k++)
                df_insert(d, k);
            i = i + prev_len - 2;
            have_prev = 0;
            continue;
        }
        if (have_prev) {
            d->tokens[ntok].v = d->in[i - 1];
            d->tokens[ntok].dist = 0;
            ntok++;
        }
        prev_len = cur_len;
        prev_dist = cur_dist;
        have_prev = 1;
    }
    if (have_prev) {
        /* the last position's match (if any) was limited to end */
        if (prev_len >= MIN_MATCH) {
            d->tokens[ntok].v = (uint16_t)prev_len;
            d->tokens[ntok].dist = (uint16_t)prev_dist;
        } else {
            d->tokens[ntok].v = d->in[end - 1];
            d->tokens[ntok].dist = 0;
        }
        ntok++;
    }
    return ntok;
}

/* zlib stream of in[0, n) appended to out. */
static int zlib_compress(buf_t *out, const uint8_t *in, size_t n)
{
    deflater_t *d = malloc(sizeof *d);
    if (!d)
        return -1;
    d->in = in;
    d->n = n;
    for (size_t h = 0; h < (1u << HASH_BITS); h++)
        d->head[h] = NO_POS;
    for (size_t h = 0; h < WSIZE; h++)
        d->prev[h] = NO_POS;
    /* Fixed codes are canonical: consecutive values within each length range. */
    for (unsigned s = 0; s < 288; s++) {
        unsigned code = s < 144 ? 0x30 + s : s < 256 ? 0x190 + (s - 144)
                                           : s < 280 ? s - 256 : 0xC0 + (s - 280);
        d->lit_code[s] = (uint16_t)reverse_bits(code, fixed_lit_len(s));
    }
    for (unsigned len = MIN_MATCH, c = 0; len <= MAX_MATCH; len++) {
        while (c < 28 && len_base[c + 1] <= len)
            c++;
        d->len_code[len] = (uint8_t)c;  /* 258 -> code 285, never 284 + 31 */
    }

    bitwriter_t w = {out, 0, 0};
    buf_byte(out, 0x78);    /* CM 8, CINFO 7: 32 KB window */
    buf_byte(out, 0xDA);    /* FLEVEL 3; (0x78 << 8 | 0xDA) % 31 == 0 */
    size_t pos = 0;
    do {
        size_t piece = n - pos < PIECE_MAX ? n - pos : PIECE_MAX;
        int final = pos + piece == n;
        size_t ntok = df_tokens(d, pos, pos + piece);
        uint64_t fixed_bits = 3 + 7;    /* header, end of block */
        for (size_t k = 0; k < ntok; k++)
            fixed_bits += token_bits(d, d->tokens[k]);
        uint64_t pad = (8 - (w.n + 3) % 8) % 8;
        uint64_t stored_bits = 3 + pad + 32 + 8 * (uint64_t)piece;
        if (stored_bits < fixed_bits)
            df_write_stored(&w, in + pos, piece, final);
        else
            df_write_fixed(&w, d, ntok, final);
        pos += piece;
    } while (pos < n);
    bw_flush(&w);
    buf_be32(out, png_adler32(1, in, n));
    free(d);
    return out->failed ? -1 : 0;
}

/* ------------------------------------------------------------------ */
/* PNG filters                                                         */

static uint8_t paeth(uint8_t a, uint8_t b, uint8_t c)
{
    int p = a + b - c;
    int pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* Predictor of byte i of a row with bpp bytes per pixel; prior is the
 * previous row after unfiltering (NULL for the first row: all zero). */
static uint8_t predict(int type, const uint8_t *row, const uint8_t *prior, size_t i, size_t bpp)
{
    uint8_t a = i >= bpp ? row[i - bpp] : 0;
    uint8_t b = prior ? prior[i] : 0;
    uint8_t c = i >= bpp && prior ? prior[i - bpp] : 0;
    switch (type) {
    case 1: return a;
    case 2: return b;
    case 3: return (uint8_t)((a + b) / 2);
    case 4: return paeth(a, b, c);
    default: return 0;
    }
}

/* ------------------------------------------------------------------ */
/* PNG encoder                                                         */

static const uint8_t png_signature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};

static void png_chunk(buf_t *b, const char type[4], const uint8_t *data, size_t n)
{
    uint8_t t[4];
    memcpy(t, type, 4);
    buf_be32(b, (uint32_t)n);
    buf_put(b, t, 4);
    buf_put(b, data, n);
    buf_be32(b, png_crc32(png_crc32(0, t, 4), data, n));
}

static int check_dims(int width, int height, img_error_t *err)
{
    if (width < 1 || height < 1 || width > IMG_MAX_DIM || height > IMG_MAX_DIM)
        return fail(err, "image size %dx%d outside 1..%d", width, height, IMG_MAX_DIM);
    return 0;
}

int png_encode(const uint8_t *rgb, int width, int height, uint8_t **out, size_t *out_len,
               img_error_t *err)
{
    if (!rgb || !out || !out_len)
        return fail(err, "png_encode: NULL argument");
    *out = NULL;
    *out_len = 0;
    if (check_dims(width, height, err))
        return -1;
    /* <= 16384 * (1 + 3 * 16384) bytes: ~805 MB, well inside size_t on a 64-bit host;
     * checked for 32-bit hosts. */
    size_t w = (size_t)width, h = (size_t)height, stride = 3 * w, row = 1 + stride;
    if (row > SIZE_MAX / h)
        return fail(err, "image too large");
    uint8_t *raw = malloc(row * h);
    uint8_t *cand = malloc(5 * stride);
    if (!raw || !cand) {
        free(raw);
        free(cand);
        return fail(err, "out of memory");
    }
    for (size_t y = 0; y < h; y++) {
        const uint8_t *cur = rgb + y * stride;
        const uint8_t *prior = y ? rgb + (y - 1) * stride : NULL;
        int best = 0;
        unsigned long best_cost = 0;
        for (int t = 0; t < 5; t++) {
            uint8_t *f = cand + (size_t)t * stride;
            unsigned long cost = 0;
            for (size_t i = 0; i < stride; i++) {
                f[i] = (uint8_t)(cur[i] - predict(t, cur, prior, i, 3));
                cost += f[i] < 128 ? f[i] : 256u - f[i];
            }
            if (t == 0 || cost < best_cost) {
                best = t;
                best_cost = cost;
            }
        }
        raw[y * row] = (uint8_t)best;
        memcpy(raw + y * row + 1, cand + (size_t)best * stride, stride);
    }
    free(cand);

    buf_t b = {0};
    uint8_t ihdr[13];
    put_be32(ihdr, (uint32_t)width);
    put_be32(ihdr + 4, (uint32_t)height);
    ihdr[8] = 8;    /* bit depth */
    ihdr[9] = 2;    /* colour type: RGB */
    ihdr[10] = 0;   /* deflate */
    ihdr[11] = 0;   /* adaptive filtering */
    ihdr[12] = 0;   /* no interlace */
    buf_put(&b, png_signature, sizeof png_signature);
    png_chunk(&b, "IHDR", ihdr, sizeof ihdr);

    buf_t z = {0};
    int rc = zlib_compress(&z, raw, row * h);
    free(raw);
    if (rc != 0) {
        free(z.p);
        free(b.p);
        return fail(err, "out of memory");
    }
    /* IDAT chunks of at most 1 MB (any split is valid; lengths stay far below 2^31). */
    for (size_t pos = 0; pos < z.len;) {
        size_t n = z.len - pos < ((size_t)1 << 20) ? z.len - pos : (size_t)1 << 20;
        png_chunk(&b, "IDAT", z.p + pos, n);
        pos += n;
    }
    free(z.p);
    png_chunk(&b, "IEND", NULL, 0);
    if (b.failed) {
        free(b.p);
        return fail(err, "out of memory");
    }
    *out = b.p;
    *out_len = b.len;
    return 0;
}

/* ------------------------------------------------------------------ */
/* Inflate                                                             */

#define HUFF_MAX_BITS 15

typedef struct huff {
    uint16_t tab[1u << HUFF_MAX_BITS];  /* (symbol << 4) | length; 0 = no code */
    unsigned bits;                      /* index width: the longest code length */
} huff_t;

typedef struct bitreader {
    const uint8_t *p;
    size_t n, pos;
    uint64_t buf;
    unsigned cnt;   /* valid bits in buf */
} bitreader_t;

typedef struct inflater {
    bitreader_t br;
    uint8_t *out;
    size_t cap, len;
    huff_t lit, dist, clen;
    img_error_t *err;
} inflater_t;

static void br_refill(bitreader_t *b)
{
    while (b->cnt <= 56 && b->pos < b->n) {
        b->buf |= (uint64_t)b->p[b->pos++] << b->cnt;
        b->cnt += 8;
    }
}

/* n in 0..16 */
static int br_bits(inflater_t *s, unsigned n, unsigned *v)
{
    bitreader_t *b = &s->br;
    *v = 0; /* defined on every path */
    if (b->cnt < n)
        br_refill(b);
    if (b->cnt < n)
        return fail(s->err, "zlib stream truncated");
    *v = (unsigned)(b->buf & ((1u << n) - 1u));
    b->buf >>= n;
    b->cnt -= n;
    return 0;
}

/* Canonical Huffman code from code lengths (RFC 1951, 3.2.2). An over-
 * subscribed set is an error; an incomplete one is accepted (its unused
 * bit patterns stay 0 and are an error when met), which covers the legal
 * single-code distance tree. */
static int huff_build(inflater_t *s, huff_t *h, const uint8_t *lens, unsigned n, const char *what)
{
    unsigned count[HUFF_MAX_BITS + 1] = {0}, next[HUFF_MAX_BITS + 1];
    for (unsigned i = 0; i < n; i++)
        count[lens[i]]++;
    count[0] = 0;
    long left = 1;
    h->bits = 0;
    for (unsigned l = 1; l <= HUFF_MAX_BITS; l++) {
        left = 2 * left - (long)count[l];
        if (left < 0)
            return fail(s->err, "invalid %s code (over-subscribed)", what);
        if (count[l])
            h->bits = l;
    }
    if (h->bits == 0)
        h->bits = 1;    /* no codes at all: every lookup fails */
    size_t size = (size_t)1 << h->bits;
    memset(h->tab, 0, size * sizeof h->tab[0]);
    unsigned code = 0;
    next[0] = 0;
    for (unsigned l = 1; l <= HUFF_MAX_BITS; l++) {
        code = (code + count[l - 1]) << 1;
        next[l] = code;
    }
    for (unsigned sym = 0; sym < n; sym++) {
        unsigned l = lens[sym];
        if (l == 0)
            continue;
        size_t r = reverse_bits(next[l]++, l);
        for (size_t k = r; k < size; k += (size_t)1 << l)
            h->tab[k] = (uint16_t)(sym << 4 | l);
    }
    return 0;
}

static int huff_decode(inflater_t *s, const huff_t *h, unsigned *sym)
{
    bitreader_t *b = &s->br;
    *sym = 0; /* defined on every path */
    if (b->cnt < h->bits)
        br_refill(b);
    /* near the end of the input fewer than h->bits may remain: the missing
     * high bits read as 0, and a code longer than what remains is an error */
    unsigned e = h->tab[b->buf & (((uint64_t)1 << h->bits) - 1u)];
    unsigned l = e & 15u;
    if (l == 0)
        return fail(s->err, "invalid Huffman code in zlib stream");
    if (l > b->cnt)
        return fail(s->err, "zlib stream truncated");
    b->buf >>= l;
    b->cnt -= l;
    *sym = e >> 4;
    return 0;
}

static int inflate_stored(inflater_t *s)
{
    bitreader_t *b = &s->br;
    unsigned len, nlen, v;
    /* drop to the byte boundary: the buffered bits are whole bytes after this */
    b->buf >>= b->cnt % 8;
    b->cnt -= b->cnt % 8;
    if (br_bits(s, 16, &len) || br_bits(s, 16, &nlen))
        return -1;
    if ((len ^ 0xFFFFu) != nlen)
        return fail(s->err, "stored block length check failed");
    if (len > s->cap - s->len)
        return fail(s->err, "more image data than the header allows");
    while (len > 0 && b->cnt > 0) {
        if (br_bits(s, 8, &v))
            return -1;
        s->out[s->len++] = (uint8_t)v;
        len--;
    }
    if (len > b->n - b->pos)
        return fail(s->err, "zlib stream truncated");
    memcpy(s->out + s->len, b->p + b->pos, len);
    s->len += len;
    b->pos += len;
    return 0;
}

static int inflate_codes(inflater_t *s)
{
    for (;;) {
        unsigned sym, v;
        if (huff_decode(s, &s->lit, &sym))
            return -1;
        if (sym < 256) {
            if (s->len >= s->cap)
                return fail(s->err, "more image data than the header allows");
            s->out[s->len++] = (uint8_t)sym;
            continue;
        }
        if (sym == 256)
            return 0;
        sym -= 257;
        if (sym >= 29)
            return fail(s->err, "invalid length code in zlib stream");
        if (br_bits(s, len_extra[sym], &v))
            return -1;
        size_t len = len_base[sym] + v;
        if (huff_decode(s, &s->dist, &sym))
            return -1;
        if (sym >= 30)
            return fail(s->err, "invalid distance code in zlib stream");
        if (br_bits(s, dist_extra[sym], &v))
            return -1;
        size_t dist = dist_base[sym] + v;
        if (dist > s->len)
            return fail(s->err, "zlib distance too far back");
        if (len > s->cap - s->len)
            return fail(s->err, "more image data than the header allows");
        /* byte by byte: the source may overlap the bytes being written */
        uint8_t *o = s->out + s->len;
        const uint8_t *src = o - dist;
        for (size_t k = 0; k < len; k++)
            o[k] = src[k];
        s->len += len;
    }
}

static int inflate_fixed(inflater_t *s)
{
    uint8_t lens[288 + 30];
    for (unsigned i = 0; i < 288; i++)
        lens[i] = (uint8_t)fixed_lit_len(i);
    for (unsigned i = 0; i < 30; i++)
        lens[288 + i] = 5;
    if (huff_build(s, &s->lit, lens, 288, "literal/length") ||
        huff_build(s, &s->dist, lens + 288, 30, "distance"))
        return -1;
    return inflate_codes(s);
}

static int inflate_dynamic(inflater_t *s)
{
    static const uint8_t order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5,
                                      11, 4, 12, 3, 13, 2, 14, 1, 15};
    unsigned hlit, hdist, hclen, v;
    uint8_t lens[286 + 30];
    uint8_t cl[19] = {0};
    if (br_bits(s, 5, &hlit) || br_bits(s, 5, &hdist) || br_bits(s, 4, &hclen))
        return -1;
    hlit += 257;
    hdist += 1;
    hclen += 4;
    if (hlit > 286 || hdist > 30)
        return fail(s->err, "invalid dynamic block header (%u literal/length, %u distance codes)",
                    hlit, hdist);
    for (unsigned i = 0; i < hclen; i++) {
        if (br_bits(s, 3, &v))
            return -1;
        cl[order[i]] = (uint8_t)v;
    }
    if (huff_build(s, &s->clen, cl, 19, "code length"))
        return -1;
    for (unsigned i = 0; i < hlit + hdist;) {
        unsigned sym, rep;
        uint8_t val = 0;
        if (huff_decode(s, &s->clen, &sym))
            return -1;
        if (sym < 16) {
            lens[i++] = (uint8_t)sym;
            continue;
        }
        if (sym == 16) {
            if (i == 0)
                return fail(s->err, "code length repeat with no previous length");
            val = lens[i - 1];
            if (br_bits(s, 2, &rep))
                return -1;
            rep += 3;
        } else if (sym == 17) {
            if (br_bits(s, 3, &rep))
                return -1;
            rep += 3;
        } else {
            if (br_bits(s, 7, &rep))
                return -1;
            rep += 11;
        }
        if (rep > hlit + hdist - i)
            return fail(s->err, "code lengths overrun the dynamic block header");
        while (rep--)
            lens[i++] = val;
    }
    if (lens[256] == 0)
        return fail(s->err, "dynamic block without an end-of-block code");
    if (huff_build(s, &s->lit, lens, hlit, "literal/length") ||
        huff_build(s, &s->dist, lens + hlit, hdist, "distance"))
        return -1;
    return inflate_codes(s);
}

/* Inflate the zlib stream in[0, n) into exactly cap bytes at out. */
static int zlib_decompress(const uint8_t *in, size_t n, uint8_t *out, size_t cap,
                           img_error_t *err)
{
    if (n < 2)
        return fail(err, "zlib stream truncated");
    unsigned cmf = in[0], flg = in[1];
    if ((cmf & 15u) != 8 || (cmf >> 4) > 7)
        return fail(err, "not a deflate zlib stream (CMF 0x%02X)", cmf);
    if ((cmf << 8 | flg) % 31u != 0)
        return fail(err, "bad zlib header check");
    if (flg & 0x20u)
        return fail(err, "zlib preset dictionary not supported");
    inflater_t *s = malloc(sizeof *s);
    if (!s)
        return fail(err, "out of memory");
    memset(&s->br, 0, sizeof s->br);
    s->br.p = in;
    s->br.n = n;
    s->br.pos = 2;
    s->out = out;
    s->cap = cap;
    s->len = 0;
    s->err = err;
    int rc = 0;
    unsigned final = 0, type;
    while (rc == 0 && !final) {
        if (br_bits(s, 1, &final) || br_bits(s, 2, &type)) {
            rc = -1;
            break;
        }
        switch (type) {
        case 0: rc = inflate_stored(s); break;
        case 1: rc = inflate_fixed(s); break;
        case 2: rc = inflate_dynamic(s); break;
        default: rc = fail(err, "invalid deflate block type 3"); break;
        }
    }
    if (rc == 0 && s->len != cap)
        rc = fail(err, "image data too short (%zu of %zu bytes)", s->len, cap);
    if (rc == 0) {
        unsigned b0, b1, b2, b3;
        s->br.buf >>= s->br.cnt % 8;
        s->br.cnt -= s->br.cnt % 8;
        if (br_bits(s, 8, &b0) || br_bits(s, 8, &b1) || br_bits(s, 8, &b2) ||
            br_bits(s, 8, &b3))
            rc = fail(err, "zlib stream truncated (no Adler-32)");
        else if (((uint32_t)b0 << 24 | (uint32_t)b1 << 16 | (uint32_t)b2 << 8 | b3) !=
                 png_adler32(1, out, cap))
            rc = fail(err, "zlib Adler-32 mismatch");
    }
    free(s);
    return rc;
}

/* ------------------------------------------------------------------ */
/* PNG decoder                                                         */

static int chunk_is(const uint8_t *type, const char *name)
{
    return memcmp(type, name, 4) == 0;
}

static int is_letter(uint8_t c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
}

int png_decode(const uint8_t *data, size_t len, uint8_t **rgb, int *width, int *height,
               img_error_t *err)
{
    if (!data || !rgb || !width || !height)
        return fail(err, "png_decode: NULL argument");
    *rgb = NULL;
    *width = *height = 0;
    if (len < 8 || memcmp(data, png_signature, 8) != 0)
        return fail(err, "not a PNG file (bad signature)");

    uint32_t w = 0, h = 0;
    unsigned channels = 0;
    buf_t idat = {0};
    int seen_ihdr = 0, seen_iend = 0;
    size_t pos = 8;
    while (!seen_iend) {
        if (len - pos < 12) {
            free(idat.p);
            return fail(err, "PNG truncated (no IEND chunk)");
        }
        uint32_t clen = get_be32(data + pos);
        const uint8_t *type = data + pos + 4;
        if (clen > 0x7FFFFFFFu || clen > len - pos - 12) {
            free(idat.p);
            return fail(err, "PNG truncated or bad chunk length");
        }
        for (int i = 0; i < 4; i++) {
            if (!is_letter(type[i])) {
                free(idat.p);
                return fail(err, "bad PNG chunk type at offset %zu", pos);
            }
        }
        const uint8_t *body = type + 4;
        if (png_crc32(0, type, 4 + (size_t)clen) != get_be32(body + clen)) {
            free(idat.p);
            return fail(err, "CRC mismatch in %.4s chunk", (const char *)type);
        }
        pos += 12 + (size_t)clen;
        if (!seen_ihdr && !chunk_is(type, "IHDR")) {
            free(idat.p);
            return fail(err, "first PNG chunk is %.4s, not IHDR", (const char *)type);
        }
        if (chunk_is(type, "IHDR")) {
            if (seen_ihdr || clen != 13) {
                free(idat.p);
                return fail(err, "%s", seen_ihdr ? "second IHDR chunk" : "bad IHDR length");
            }
            seen_ihdr = 1;
            w = get_be32(body);
            h = get_be32(body + 4);
            unsigned depth = body[8], ctype = body[9];
            if (w == 0 || h == 0 || w > IMG_MAX_DIM || h > IMG_MAX_DIM)
                return fail(err, "PNG size %ux%u outside 1..%d", (unsigned)w, (unsigned)h,
                            IMG_MAX_DIM);
            switch (ctype) {
            case 0: channels = 1; break;
            case 2: channels = 3; break;
            case 4: channels = 2; break;
            case 6: channels = 4; break;
            case 3: return fail(err, "palette PNGs (colour type 3) are not supported");
            default: return fail(err, "invalid PNG colour type %u", ctype);
            }
            if (depth != 8)
                return fail(err, "PNG bit depth %u not supported (only 8)", depth);
            if (body[10] != 0 || body[11] != 0)
                return fail(err, "unknown PNG compression or filter method");
            if (body[12] != 0)
                return fail(err, "interlaced PNGs are not supported");
        } else if (chunk_is(type, "IDAT")) {
            buf_put(&idat, body, clen);
            if (idat.failed) {
                free(idat.p);
                return fail(err, "out of memory");
            }
        } else if (chunk_is(type, "IEND")) {
            seen_iend = 1;
        } else if (chunk_is(type, "PLTE")) {
            /* a suggested palette for truecolour images: not needed */
        } else if (!(type[0] & 0x20)) {
            free(idat.p);
            return fail(err, "unknown critical PNG chunk %.4s", (const char *)type);
        }
        /* other ancillary chunks are skipped */
    }
    if (idat.len == 0) {
        free(idat.p);
        return fail(err, "PNG has no IDAT chunk");
    }

    /* raw size <= 16384 * (1 + 4 * 16384) ~ 1.07e9: checked against SIZE_MAX anyway */
    size_t stride = (size_t)w * channels, row = stride + 1;
    if (row > SIZE_MAX / h || (size_t)w * 3 > SIZE_MAX / h) {
        free(idat.p);
        return fail(err, "PNG too large");
    }
    uint8_t *raw = malloc(row * h);
    uint8_t *img = malloc((size_t)w * 3 * h);
    if (!raw || !img) {
        free(raw);
        free(img);
        free(idat.p);
        return fail(err, "out of memory");
    }
    int rc = zlib_decompress(idat.p, idat.len, raw, row * h, err);
    free(idat.p);
    for (size_t y = 0; rc == 0 && y < h; y++) {
        uint8_t *r = raw + y * row;
        const uint8_t *prior = y ? raw + (y - 1) * row + 1 : NULL;
        int ft = r[0];
        if (ft > 4) {
            rc = fail(err, "invalid PNG filter type %d in row %zu", ft, y);
            break;
        }
        uint8_t *px = r + 1;
        if (ft != 0)
            for (size_t i = 0; i < stride; i++)
                px[i] = (uint8_t)(px[i] + predict(ft, px, prior, i, channels));
        uint8_t *o = img + y * (size_t)w * 3;
        for (size_t x = 0; x < w; x++) {
            const uint8_t *p = px + x * channels;
            if (channels >= 3) {
                o[3 * x] = p[0];
                o[3 * x + 1] = p[1];
                o[3 * x + 2] = p[2];
            } else {
                o[3 * x] = o[3 * x + 1] = o[3 * x + 2] = p[0];
            }
        }
    }
    free(raw);
    if (rc != 0) {
        free(img);
        return -1;
    }
    *rgb = img;
    *width = (int)w;
    *height = (int)h;
    return 0;
}

/* ------------------------------------------------------------------ */
/* PPM                                                                 */

int ppm_encode(const uint8_t *rgb, int width, int height, uint8_t **out, size_t *out_len,
               img_error_t *err)
{
    if (!rgb || !out || !out_len)
        return fail(err, "ppm_encode: NULL argument");
    *out = NULL;
    *out_len = 0;
    if (check_dims(width, height, err))
        return -1;
    char head[64];
    int hn = snprintf(head, sizeof head, "P6\n%d %d\n255\n", width, height);
    size_t n = (size_t)width * 3;
    if (n > (SIZE_MAX - 64) / (size_t)height)
        return fail(err, "image too large");
    n *= (size_t)height;
    uint8_t *p = malloc((size_t)hn + n);
    if (!p)
        return fail(err, "out of memory");
    memcpy(p, head, (size_t)hn);
    memcpy(p + hn, rgb, n);
    *out = p;
    *out_len = (size_t)hn + n;
    return 0;
}

static int is_space(uint8_t c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Skip whitespace and comments, then read a decimal number <= limit. */
static int ppm_number(const uint8_t *d, size_t len, size_t *pos, long limit, long *out)
{
    size_t p = *pos;
    for (;;) {
        while (p < len && is_space(d[p]))
            p++;
        if (p < len && d[p] == '#') {
            while (p < len && d[p] != '\n' && d[p] != '\r')
                p++;
            continue;
        }
        break;
    }
    if (p >= len || d[p] < '0' || d[p] > '9')
        return -1;
    long v = 0;
    while (p < len && d[p] >= '0' && d[p] <= '9') {
        v = v * 10 + (d[p] - '0');
        if (v > limit)
            return -1;
        p++;
    }
    *pos = p;
    *out = v;
    return 0;
}

int ppm_decode(const uint8_t *data, size_t len, uint8_t **rgb, int *width, int *height,
               img_error_t *err)
{
    if (!data || !rgb || !width || !height)
        return fail(err, "ppm_decode: NULL argument");
    *rgb = NULL;
    *width = *height = 0;
    if (len < 2 || data[0] != 'P' || data[1] != '6')
        return fail(err, "not a binary PPM (P6) file");
    size_t pos = 2;
    long w, h, maxval;
    if (pos >= len || !is_space(data[pos]))
        return fail(err, "bad PPM header");
    if (ppm_number(data, len, &pos, IMG_MAX_DIM, &w) ||
        ppm_number(data, len, &pos, IMG_MAX_DIM, &h))
        return fail(err, "bad PPM header (size missing or outside 1..%d)", IMG_MAX_DIM);
    if (ppm_number(data, len, &pos, 65535, &maxval))
        return fail(err, "bad PPM header (maxval)");
    if (w < 1 || h < 1)
        return fail(err, "PPM size %ldx%ld outside 1..%d", w, h, IMG_MAX_DIM);
    if (maxval != 255)
        return fail(err, "PPM maxval %ld not supported (only 255)", maxval);
    if (pos >= len || !is_space(data[pos]))
        return fail(err, "bad PPM header (no whitespace after maxval)");
    pos++;
    size_t n = (size_t)w * 3 * (size_t)h;   /* <= 805 MB: no overflow for sizes <= 16384 */
    if (len - pos < n)
        return fail(err, "PPM truncated (%zu of %zu pixel bytes)", len - pos, n);
    uint8_t *img = malloc(n);
    if (!img)
        return fail(err, "out of memory");
    memcpy(img, data + pos, n);
    *rgb = img;
    *width = (int)w;
    *height = (int)h;
    return 0;
}

/* ------------------------------------------------------------------ */
/* Files                                                               */

static int ends_with_ppm(const char *path)
{
    size_t n = strlen(path);
    if (n < 4)
        return 0;
    const char *e = path + n - 4;
    return e[0] == '.' && (e[1] | 0x20) == 'p' && (e[2] | 0x20) == 'p' && (e[3] | 0x20) == 'm';
}

static int write_all(int fd, const uint8_t *p, size_t n)
{
    while (n > 0) {
        ssize_t k = write(fd, p, n);
        if (k < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        p += k;
        n -= (size_t)k;
    }
    return 0;
}

int img_write(const char *path, const uint8_t *rgb, int width, int height, img_error_t *err)
{
    if (!path || !*path)
        return fail(err, "img_write: no file name");
    uint8_t *data;
    size_t n;
    int rc = ends_with_ppm(path) ? ppm_encode(rgb, width, height, &data, &n, err)
                                 : png_encode(rgb, width, height, &data, &n, err);
    if (rc != 0)
        return fail_prefix(err, path);

    size_t plen = strlen(path);
    char *tmp = malloc(plen + 5);
    if (!tmp) {
        free(data);
        return fail(err, "%s: out of memory", path);
    }
    memcpy(tmp, path, plen);
    memcpy(tmp + plen, ".tmp", 5);

    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (fd < 0) {
        int e = errno;
        fail(err, "%s: %s", tmp, strerror(e));
        free(tmp);
        free(data);
        return -1;
    }
    const char *step = tmp;
    int e = 0;
    if (write_all(fd, data, n) != 0 || (fsync(fd) != 0 && errno != EINVAL))
        e = errno;
    if (close(fd) != 0 && e == 0)
        e = errno;
    if (e == 0 && rename(tmp, path) != 0) {
        e = errno;
        step = path;
    }
    free(data);
    if (e != 0) {
        unlink(tmp);
        fail(err, "%s: %s", step, strerror(e));
        free(tmp);
        return -1;
    }
    free(tmp);
    return 0;
}

#define IMG_MAX_FILE ((size_t)1 << 31)  /* larger than any image within IMG_MAX_DIM */

int img_read(const char *path, uint8_t **rgb, int *width, int *height, img_error_t *err)
{
    if (!path || !rgb || !width || !height)
        return fail(err, "img_read: NULL argument");
    *rgb = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return fail(err, "%s: %s", path, strerror(errno));
    buf_t b = {0};
    for (;;) {
        if (buf_reserve(&b, 65536) != 0)
            break;
        size_t k = fread(b.p + b.len, 1, 65536, f);
        b.len += k;
        if (k < 65536 || b.len > IMG_MAX_FILE)
            break;
    }
    int e = ferror(f) ? errno : 0;
    fclose(f);
    if (b.failed || e != 0 || b.len > IMG_MAX_FILE) {
        free(b.p);
        if (e != 0)
            return fail(err, "%s: %s", path, strerror(e));
        return fail(err, "%s: %s", path, b.failed ? "out of memory" : "file too large");
    }
    int rc;
    if (b.len >= 8 && memcmp(b.p, png_signature, 8) == 0)
        rc = png_decode(b.p, b.len, rgb, width, height, err);
    else if (b.len >= 2 && b.p[0] == 'P' && b.p[1] == '6')
        rc = ppm_decode(b.p, b.len, rgb, width, height, err);
    else
        rc = fail(err, "not a PNG or binary PPM file");
    free(b.p);
    return rc != 0 ? fail_prefix(err, path) : 0;
}
