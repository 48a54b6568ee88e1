/*
 * fixel scene and OBJ text parsers (integer only: numbers are converted
 * from decimal text straight to Q16.16 with round-to-nearest, no floating
 * point, so a device could parse scenes from its own storage).
 *
 * The parsers never touch files: the caller hands them text, and a
 * loader callback supplies the text of each `mesh FILE.obj` (the caller
 * resolves the path relative to the scene file's directory). All memory
 * comes from a caller-provided arena; nothing is allocated.
 *
 * Errors: a negative return (-EINVAL for bad input, -ENOMEM when the arena
 * is too small, the loader's own negative code otherwise) and err filled
 * with the file name, line (1-based, 0 when not about a line) and a
 * message, to be printed as "FILE:LINE: message". A loader error that names
 * a file but no line is reported at the `mesh` statement that asked for it:
 * "SCENE:LINE: mesh 'NAME': FILE: message".
 */
#ifndef FIXEL_PARSE_H
#define FIXEL_PARSE_H

#include <stddef.h>
#include "fixel/scene.h"

typedef struct fx_arena {
    unsigned char *base;
    size_t size;
    size_t used;
} fx_arena_t;

void fx_arena_init(fx_arena_t *arena, void *base, size_t size);
/* Aligned (8 bytes) allocation from the arena; NULL when it is full. */
void *fx_arena_alloc(fx_arena_t *arena, size_t bytes);

typedef struct fx_parse_error {
    char file[256];
    int line;
    char message[200];
} fx_parse_error_t;

/* Supplies the text of a mesh file named in a scene (path exactly as
 * written in the scene). Return 0 and set *text, *len (the text must stay
 * valid until fx_scene_parse returns), or a negative error code and write
 * a message into err (file and message; line 0). */
typedef int (*fx_load_fn)(void *ctx, const char *path, const char **text, size_t *len,
                          fx_parse_error_t *err);

/* Parse a scene file. `filename` is only used in error messages. On
 * success the scene (its materials, meshes, objects) lives in the arena. */
int fx_scene_parse(fx_scene_t *scene, const char *text, size_t len, const char *filename,
                   fx_load_fn load, void *load_ctx, fx_arena_t *arena, fx_parse_error_t *err);

/* Parse a Wavefront OBJ mesh (v, vn, f; polygons as fans; missing normals
 * from area-weighted face normals). `filename` is only used in messages. */
int fx_obj_parse(fx_mesh_t *mesh, const char *text, size_t len, const char *filename,
                 fx_arena_t *arena, fx_parse_error_t *err);

/* Decimal number text -> Q16.16, rounded to nearest; accepts "-1.5", "2",
 * "1e-3", "+.5". Returns 0, or -EINVAL when the token is not a number or
 * its value is outside the Q16.16 range. */
int fx_parse_q16(const char *s, size_t n, q16_16_t *out);

#endif /* FIXEL_PARSE_H */
