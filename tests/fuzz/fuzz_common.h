/*
 * Shared pieces of the libFuzzer harnesses (tests/fuzz/fuzz_*.c).
 *
 * A fuzz input is a scene's text, optionally followed by a line "#obj" and
 * the text of an OBJ mesh that every `mesh NAME FILE.obj` statement gets;
 * without that line, meshes get a unit cube. The parsers never see files.
 */
#ifndef FIXEL_FUZZ_COMMON_H
#define FIXEL_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fixel/parse.h"

static const char fuzz_cube_obj[] =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\n"
    "f 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

typedef struct fuzz_input {
    const char *scene, *obj;
    size_t scene_len, obj_len;
} fuzz_input_t;

static inline void fuzz_split(const uint8_t *data, size_t size, fuzz_input_t *in)
{
    static const char sep[] = "\n#obj\n";
    const char *s = (const char *)data;
    in->scene = s;
    in->scene_len = size;
    in->obj = fuzz_cube_obj;
    in->obj_len = sizeof fuzz_cube_obj - 1;
    for (size_t i = 0; size >= sizeof sep - 1 && i <= size - (sizeof sep - 1); i++)
        if (memcmp(s + i, sep, sizeof sep - 1) == 0) {
            in->scene_len = i + 1;
            in->obj = s + i + sizeof sep - 1;
            in->obj_len = size - i - (sizeof sep - 1);
            break;
        }
}

/* fx_load_fn: the input's OBJ part for every mesh path. */
static inline int fuzz_load(void *ctx, const char *path, const char **text, size_t *len,
                            fx_parse_error_t *err)
{
    const fuzz_input_t *in = ctx;
    (void)path;
    (void)err;
    *text = in->obj;
    *len = in->obj_len;
    return 0;
}

#define FUZZ_ARENA (4u << 20)

/* Parse the input's scene into a static arena (a fresh 4 MB malloc per
 * input is slow under ASan); 0 on success. */
static inline int fuzz_parse(const uint8_t *data, size_t size, fx_scene_t *scene, fuzz_input_t *in)
{
    static unsigned char mem[FUZZ_ARENA];
    fx_arena_t arena;
    fx_parse_error_t err;
    int rc;
    fuzz_split(data, size, in);
    fx_arena_init(&arena, mem, sizeof mem);
    rc = fx_scene_parse(scene, in->scene, in->scene_len, "fuzz.scene", fuzz_load, in, &arena, &err);
    /* an error always comes with a message, never an internal one */
    if (rc != 0 && (err.message[0] == '\0' || strncmp(err.message, "internal", 8) == 0))
        abort();
    return rc;
}

#endif
